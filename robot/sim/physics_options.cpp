#include "robot/sim/physics_options.h"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::robot::sim {
namespace {

void in_range(double value, double lo, double hi, const char* field) {
  core::check_range("physics", field, value, lo, hi);
}

std::vector<std::pair<const char*, double*>> scalars(PhysicsOptions& o) {
  return {{"timestep", &o.timestep},
          {"settle_seconds", &o.settle_seconds},
          {"rest_speed", &o.rest_speed},
          {"tip_radius", &o.tip_radius},
          {"servo_stiffness", &o.servo_stiffness},
          {"push_force", &o.push_force},
          {"lift_force", &o.lift_force},
          {"gripper_max_opening", &o.gripper_max_opening},
          {"grip_force", &o.grip_force},
          {"finger_friction", &o.finger_friction},
          {"approach_distance", &o.approach_distance},
          {"push_travel", &o.push_travel},
          {"push_depth", &o.push_depth},
          {"push_scatter", &o.push_scatter},
          {"press_depth", &o.press_depth},
          {"button_stiffness", &o.button_stiffness},
          {"button_travel", &o.button_travel},
          {"press_activation", &o.press_activation},
          {"grasp_depth", &o.grasp_depth},
          {"lift_height", &o.lift_height},
          {"min_reach", &o.min_reach},
          {"max_reach", &o.max_reach},
          {"arm_speed", &o.arm_speed},
          {"overhead_seconds", &o.overhead_seconds}};
}

}  // namespace

void PhysicsOptions::validate() const {
  in_range(timestep, 0.0005, 0.005, "timestep");
  in_range(settle_seconds, 0.1, 30.0, "settle_seconds");
  in_range(rest_speed, 1e-4, 0.1, "rest_speed");
  in_range(tip_radius, 0.003, 0.05, "tip_radius");
  in_range(servo_stiffness, 100.0, 1e5, "servo_stiffness");
  in_range(push_force, 0.5, 500.0, "push_force");
  in_range(lift_force, 0.5, 500.0, "lift_force");
  in_range(gripper_max_opening, 0.01, 0.2, "gripper_max_opening");
  in_range(grip_force, 0.5, 500.0, "grip_force");
  in_range(finger_friction, 0.05, 2.0, "finger_friction");
  in_range(approach_distance, 0.0, 0.5, "approach_distance");
  in_range(push_travel, 0.0, 0.5, "push_travel");
  in_range(push_depth, 0.0, 0.1, "push_depth");
  in_range(push_scatter, 0.0, 0.05, "push_scatter");
  in_range(press_depth, 0.0, 0.1, "press_depth");
  in_range(button_stiffness, 1.0, 1e5, "button_stiffness");
  in_range(button_travel, 0.001, 0.05, "button_travel");
  in_range(press_activation, 0.0005, button_travel, "press_activation");
  in_range(grasp_depth, 0.0, 0.1, "grasp_depth");
  in_range(lift_height, 0.01, 0.5, "lift_height");
  in_range(min_reach, 0.0, 2.0, "min_reach");
  in_range(max_reach, min_reach, 2.0, "max_reach");
  in_range(arm_speed, 0.01, 5.0, "arm_speed");
  in_range(overhead_seconds, 0.0, 60.0, "overhead_seconds");
}

PhysicsOptions physics_options_from_json(const nlohmann::json& json) {
  PhysicsOptions o;
  std::vector<core::OptionField> fields;
  std::string expected;
  for (const auto& [name, target] : scalars(o)) {
    fields.push_back({name, target});
    expected += std::string(expected.empty() ? "" : ", ") + name;
  }
  core::read_options(
      json, "physics", fields,
      [&](const std::string& key, const nlohmann::json& value) {
        if (key != "left_shoulder" && key != "right_shoulder") return false;
        if (!value.is_array() || value.size() != 3 || !value[0].is_number() || !value[1].is_number() ||
            !value[2].is_number()) {
          throw Error("physics option " + key + " must be [x, y, z]");
        }
        (key == "left_shoulder" ? o.left_shoulder : o.right_shoulder) =
            Eigen::Vector3d(value[0].get<double>(), value[1].get<double>(), value[2].get<double>());
        return true;
      },
      "", expected + ", left_shoulder, right_shoulder");
  o.validate();
  return o;
}

}  // namespace affmap::robot::sim
