#include "robot/sim/physics_options.h"

#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace affmap::robot::sim {
namespace {

std::string show(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

void in_range(double value, double lo, double hi, const char* field) {
  if (!(value >= lo && value <= hi) || !std::isfinite(value)) {
    throw Error(std::string("physics option ") + field + " must be in [" + show(lo) + ", " +
                show(hi) + "], got " + show(value));
  }
}

std::vector<std::pair<const char*, double*>> scalars(PhysicsOptions& o) {
  return {{"tip_radius", &o.tip_radius},
          {"approach_distance", &o.approach_distance},
          {"push_travel", &o.push_travel},
          {"push_depth", &o.push_depth},
          {"press_depth", &o.press_depth},
          {"press_activation", &o.press_activation},
          {"press_angle_tolerance_deg", &o.press_angle_tolerance_deg},
          {"gripper_max_opening", &o.gripper_max_opening},
          {"grasp_depth", &o.grasp_depth},
          {"lift_height", &o.lift_height},
          {"release_scatter", &o.release_scatter},
          {"release_yaw_deg", &o.release_yaw_deg},
          {"turn_gain", &o.turn_gain},
          {"push_scatter", &o.push_scatter},
          {"push_yaw_scatter_deg", &o.push_yaw_scatter_deg},
          {"min_reach", &o.min_reach},
          {"max_reach", &o.max_reach},
          {"arm_speed", &o.arm_speed},
          {"overhead_seconds", &o.overhead_seconds}};
}

}  // namespace

void PhysicsOptions::validate() const {
  in_range(tip_radius, 0.001, 0.05, "tip_radius");
  in_range(approach_distance, 0.0, 0.5, "approach_distance");
  in_range(push_travel, 0.0, 0.5, "push_travel");
  in_range(push_depth, 0.0, 0.1, "push_depth");
  in_range(press_depth, 0.0, 0.1, "press_depth");
  in_range(press_activation, 0.0, 0.05, "press_activation");
  in_range(press_angle_tolerance_deg, 0.0, 90.0, "press_angle_tolerance_deg");
  in_range(gripper_max_opening, 0.01, 0.2, "gripper_max_opening");
  in_range(grasp_depth, 0.0, 0.1, "grasp_depth");
  in_range(lift_height, 0.0, 0.5, "lift_height");
  in_range(release_scatter, 0.0, 0.1, "release_scatter");
  in_range(release_yaw_deg, 0.0, 180.0, "release_yaw_deg");
  in_range(turn_gain, 0.0, 10.0, "turn_gain");
  in_range(push_scatter, 0.0, 0.05, "push_scatter");
  in_range(push_yaw_scatter_deg, 0.0, 45.0, "push_yaw_scatter_deg");
  in_range(min_reach, 0.0, 2.0, "min_reach");
  in_range(max_reach, min_reach, 2.0, "max_reach");
  in_range(arm_speed, 0.01, 5.0, "arm_speed");
  in_range(overhead_seconds, 0.0, 60.0, "overhead_seconds");
}

PhysicsOptions physics_options_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("physics options must be a JSON object");
  PhysicsOptions o;
  auto fields = scalars(o);
  for (const auto& [key, value] : json.items()) {
    bool known = false;
    for (const auto& [name, target] : fields) {
      if (key != name) continue;
      if (!value.is_number()) throw Error("physics option " + key + " must be a number");
      *target = value.get<double>();
      known = true;
    }
    if (key == "left_shoulder" || key == "right_shoulder") {
      if (!value.is_array() || value.size() != 3 || !value[0].is_number() ||
          !value[1].is_number() || !value[2].is_number()) {
        throw Error("physics option " + key + " must be [x, y, z]");
      }
      (key == "left_shoulder" ? o.left_shoulder : o.right_shoulder) =
          Eigen::Vector3d(value[0].get<double>(), value[1].get<double>(), value[2].get<double>());
      known = true;
    }
    if (!known) throw Error("unknown physics option \"" + key + "\"");
  }
  o.validate();
  return o;
}

}  // namespace affmap::robot::sim
