#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"
#include "engine/perception/supervoxels.h"

namespace affmap::engine::perception {
namespace {

using core::show;

void check_range(const char* name, double value, double lo, double hi) {
  core::check_range("supervoxel", name, value, lo, hi);
}

const char* method_name(SupervoxelMethod m) { return m == SupervoxelMethod::organised ? "organised" : "pcl"; }

SupervoxelMethod method_from_json(const nlohmann::json& value) {
  if (!value.is_string()) throw Error("supervoxel option method must be a string (\"pcl\" or \"organised\")");
  const std::string name = value.get<std::string>();
  if (name == "pcl") return SupervoxelMethod::pcl;
  if (name == "organised") return SupervoxelMethod::organised;
  throw Error("supervoxel option method must be \"pcl\" or \"organised\", got \"" + name + "\"");
}

}  // namespace

void SupervoxelOptions::validate() const {
  if (method != SupervoxelMethod::pcl && method != SupervoxelMethod::organised) {
    throw Error("supervoxel option method must be pcl or organised, got " +
                std::to_string(static_cast<int>(method)));
  }
  check_range("voxel_resolution", voxel_resolution, 0.001, 0.1);
  check_range("seed_resolution", seed_resolution, 2.0 * voxel_resolution, 1.0);
  check_range("colour_importance", colour_importance, 0.0, 10.0);
  check_range("spatial_importance", spatial_importance, 0.0, 10.0);
  check_range("normal_importance", normal_importance, 0.0, 10.0);
  if (colour_importance + spatial_importance + normal_importance <= 0.0f) {
    throw Error("supervoxel options colour_importance, spatial_importance and normal_importance "
                "cannot all be 0");
  }
  check_range("min_voxels", min_voxels, 1, 100000);
  check_range("threads", threads, 1, 64);
}

nlohmann::json to_json(const SupervoxelOptions& o) {
  return {{"method", method_name(o.method)},
          {"voxel_resolution", core::as_written(o.voxel_resolution)},     {"seed_resolution", core::as_written(o.seed_resolution)},
          {"colour_importance", core::as_written(o.colour_importance)},   {"spatial_importance", core::as_written(o.spatial_importance)},
          {"normal_importance", core::as_written(o.normal_importance)},   {"min_voxels", core::as_written(o.min_voxels)},
          {"single_camera_transform", core::as_written(o.single_camera_transform)}, {"threads", core::as_written(o.threads)}};
}

SupervoxelOptions supervoxel_options_from_json(const nlohmann::json& json) {
  SupervoxelOptions o;
  core::read_options(
      json, "supervoxel",
      {{"voxel_resolution", &o.voxel_resolution},
       {"seed_resolution", &o.seed_resolution},
       {"colour_importance", &o.colour_importance},
       {"spatial_importance", &o.spatial_importance},
       {"normal_importance", &o.normal_importance},
       {"single_camera_transform", &o.single_camera_transform},
       {"threads", core::OptionField::Integer{&o.threads, 1, 64}}},
      [&](const std::string& key, const nlohmann::json& value) {
        if (key == "method") {
          o.method = method_from_json(value);  // its message lists the methods
        } else if (key == "min_voxels") {
          if (!value.is_number_unsigned()) throw Error("supervoxel option min_voxels must be a non-negative integer");
          o.min_voxels = static_cast<std::uint32_t>(std::min<std::uint64_t>(value.get<std::uint64_t>(), 1u << 31));
        } else {
          return false;
        }
        return true;
      },
      "",
      "method, voxel_resolution, seed_resolution, colour_importance, spatial_importance, normal_importance, "
      "min_voxels, single_camera_transform, threads");
  o.validate();
  return o;
}

}  // namespace affmap::engine::perception
