#include "engine/perception/workspace.h"

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::engine::perception {
namespace {

using core::show;

Eigen::Vector3f vector_from_json(const nlohmann::json& value, const std::string& key) {
  if (!value.is_array() || value.size() != 3) {
    throw Error("workspace option " + key + " must be an array of 3 numbers [x, y, z] in metres");
  }
  Eigen::Vector3f v;
  for (int i = 0; i < 3; ++i) {
    if (!value[static_cast<std::size_t>(i)].is_number()) {
      throw Error("workspace option " + key + " must be an array of 3 numbers [x, y, z] in metres");
    }
    v[i] = value[static_cast<std::size_t>(i)].get<float>();
  }
  return v;
}

}  // namespace

void WorkspaceBox::validate() const {
  static const char* axes[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(min[i]) || !std::isfinite(max[i]) || min[i] > max[i]) {
      throw Error(std::string("workspace box on ") + axes[i] + " must have finite min <= max, got [" +
                  show(min[i]) + ", " + show(max[i]) + "]");
    }
  }
}

nlohmann::json to_json(const WorkspaceBox& box) {
  return {{"min", {core::as_written(box.min.x()), core::as_written(box.min.y()), core::as_written(box.min.z())}},
          {"max", {core::as_written(box.max.x()), core::as_written(box.max.y()), core::as_written(box.max.z())}}};
}

WorkspaceBox workspace_from_json(const nlohmann::json& json) {
  WorkspaceBox box;
  core::read_options(
      json, "workspace", {},
      [&box](const std::string& key, const nlohmann::json& value) {
        if (key == "min") box.min = vector_from_json(value, key);
        else if (key == "max") box.max = vector_from_json(value, key);
        else return false;
        return true;
      },
      "", "min, max");
  box.validate();
  return box;
}

core::Cloud crop(const core::Cloud& cloud, const WorkspaceBox& box) {
  cloud.validate();
  box.validate();
  core::Cloud out = cloud;
  for (core::Point& p : out.points) {
    if (!box.contains(p)) p.x = p.y = p.z = NAN;
  }
  return out;
}

core::Cloud remove_invalid(const core::Cloud& cloud, std::vector<std::uint32_t>* indices) {
  cloud.validate();
  core::Cloud out;
  out.frame_id = cloud.frame_id;
  out.points.reserve(cloud.valid_count());
  if (indices) indices->clear();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].valid()) continue;
    out.points.push_back(cloud.points[i]);
    if (cloud.has_labels()) out.labels.push_back(cloud.labels[i]);
    if (indices) indices->push_back(static_cast<std::uint32_t>(i));
  }
  out.width = static_cast<std::uint32_t>(out.points.size());
  out.height = 1;
  return out;
}

}  // namespace affmap::engine::perception
