#include "robot/sim/kinect_options.h"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::robot::sim {
namespace {

using core::show;

void require(bool ok, const std::string& field, const std::string& range, double value) {
  if (!ok || !std::isfinite(value)) {
    throw Error("kinect option " + field + " must be " + range + ", got " + show(value));
  }
}

double number(const nlohmann::json& j, const std::string& key) {
  if (!j.is_number()) throw Error("kinect option " + key + " must be a number");
  return j.get<double>();
}

Eigen::Vector3d vector3(const nlohmann::json& j, const std::string& key) {
  if (!j.is_array() || j.size() != 3) throw Error("kinect option " + key + " must be [x, y, z]");
  return {number(j[0], key), number(j[1], key), number(j[2], key)};
}

void read_noise(const nlohmann::json& j, KinectNoise& n) {
  core::read_options(j, "kinect",
                     {{"min_range", &n.min_range},
                      {"max_range", &n.max_range},
                      {"depth_sigma_at_1m", &n.depth_sigma_at_1m},
                      {"quantisation", &n.quantisation},
                      {"edge_jump", &n.edge_jump},
                      {"flying_probability", &n.flying_probability},
                      {"grazing_start_deg", &n.grazing_start_deg},
                      {"grazing_end_deg", &n.grazing_end_deg},
                      {"dark_luminance", &n.dark_luminance},
                      {"colour_sigma", &n.colour_sigma}},
                     {}, "noise.");
}

}  // namespace

KinectNoise KinectNoise::none() {
  KinectNoise n;
  n.depth_sigma_at_1m = 0.0;
  n.quantisation = 0.0;
  n.flying_probability = 0.0;
  n.grazing_start_deg = 89.9;
  n.grazing_end_deg = 90.0;
  n.dark_luminance = 0.0;
  n.colour_sigma = 0.0;
  return n;
}

void KinectOptions::validate() const {
  require(width >= 8 && width <= 4096, "width", "in [8, 4096]", width);
  require(height >= 8 && height <= 4096, "height", "in [8, 4096]", height);
  require(fx > 0.0, "fx", "positive", fx);
  require(fy > 0.0, "fy", "positive", fy);
  require(cx >= 0.0 && cx <= width, "cx", "in [0, width]", cx);
  require(cy >= 0.0 && cy <= height, "cy", "in [0, height]", cy);
  const double gap = (look_at - position).norm();
  require(gap > 1e-6, "look_at", "away from position", gap);
  const Eigen::Vector3d forward = (look_at - position) / gap;
  require(std::abs(forward.z()) < 0.999, "look_at", "not straight above or below position (|dz|/distance < 0.999)",
          std::abs(forward.z()));
  const KinectNoise& n = noise;
  require(n.min_range > 0.0, "noise.min_range", "positive", n.min_range);
  require(n.max_range > n.min_range, "noise.max_range", "above min_range", n.max_range);
  require(n.depth_sigma_at_1m >= 0.0 && n.depth_sigma_at_1m <= 0.1, "noise.depth_sigma_at_1m",
          "in [0, 0.1]", n.depth_sigma_at_1m);
  require(n.quantisation >= 0.0 && n.quantisation <= 0.1, "noise.quantisation", "in [0, 0.1]",
          n.quantisation);
  require(n.edge_jump > 0.0, "noise.edge_jump", "positive", n.edge_jump);
  require(n.flying_probability >= 0.0 && n.flying_probability <= 1.0, "noise.flying_probability",
          "in [0, 1]", n.flying_probability);
  require(n.grazing_start_deg >= 0.0 && n.grazing_start_deg < n.grazing_end_deg,
          "noise.grazing_start_deg", "in [0, grazing_end_deg)", n.grazing_start_deg);
  require(n.grazing_end_deg <= 90.0, "noise.grazing_end_deg", "at most 90", n.grazing_end_deg);
  require(n.dark_luminance >= 0.0 && n.dark_luminance < 1.0, "noise.dark_luminance", "in [0, 1)",
          n.dark_luminance);
  require(n.colour_sigma >= 0.0 && n.colour_sigma <= 64.0, "noise.colour_sigma", "in [0, 64]",
          n.colour_sigma);
}

Eigen::Isometry3f KinectOptions::world_from_camera() const {
  const Eigen::Vector3d z = (look_at - position).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = position;
  return pose.cast<float>();
}

KinectOptions kinect_options_from_json(const nlohmann::json& json) {
  KinectOptions o;
  core::read_options(
      json, "kinect",
      {{"width", core::OptionField::Integer{&o.width, 8, 4096}},
       {"height", core::OptionField::Integer{&o.height, 8, 4096}},
       {"fx", &o.fx},
       {"fy", &o.fy},
       {"cx", &o.cx},
       {"cy", &o.cy}},
      [&o](const std::string& key, const nlohmann::json& value) {
        if (key == "position") o.position = vector3(value, key);
        else if (key == "look_at") o.look_at = vector3(value, key);
        else if (key == "noise") read_noise(value, o.noise);
        else return false;
        return true;
      },
      "", "width, height, fx, fy, cx, cy, position, look_at, noise");
  o.validate();
  return o;
}

}  // namespace affmap::robot::sim
