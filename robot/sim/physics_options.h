#pragma once
/// @file
/// Parameters of the primitives, the gripper and the PR2's arms (lengths in
/// metres, angles in degrees, times in seconds of simulated time).

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

namespace affmap::robot::sim {

struct PhysicsOptions {
  /// Radius of the fingertip sphere swept along push and press paths.
  double tip_radius = 0.01;
  /// Distance of the approach pose before the target along the motion.
  double approach_distance = 0.08;
  /// How far past the target a push goes (shortened by quarters when the
  /// arm does not reach that far).
  double push_travel = 0.08;
  /// How far below a top-surface target the pushing tip travels (it is never
  /// lower than tip_radius above the fixed surface underneath).
  double push_depth = 0.015;
  /// How far past the target a press goes.
  double press_depth = 0.012;
  /// A cap activates when pressed this far (or more) past first contact…
  double press_activation = 0.004;
  /// …along its axis within this angle.
  double press_angle_tolerance_deg = 30.0;
  /// Largest opening of the PR2 gripper.
  double gripper_max_opening = 0.086;
  /// How far below the target the open fingers go before closing.
  double grasp_depth = 0.02;
  /// How high a lift raises the object.
  double lift_height = 0.10;
  /// Standard deviation of where a released object lands (per horizontal
  /// axis) and of its yaw change, degrees.
  double release_scatter = 0.01;
  double release_yaw_deg = 12.0;
  /// Off-centre pushes turn the object: yaw change = −turn_gain · (lateral
  /// offset / radius) · (distance / radius), radians, at most 45°.
  double turn_gain = 0.4;
  /// Small seeded perturbation of every push: lateral (metres) and yaw (degrees).
  double push_scatter = 0.002;
  double push_yaw_scatter_deg = 2.0;

  /// Arms: shoulder (first joint) positions, world frame, and the reach of
  /// the fingertip from the shoulder.
  Eigen::Vector3d left_shoulder{-0.05, 0.188, 0.96};
  Eigen::Vector3d right_shoulder{-0.05, -0.188, 0.96};
  double min_reach = 0.25;
  double max_reach = 0.92;
  /// Fingertip speed along paths and the fixed time per primitive (planning,
  /// gripper, settling).
  double arm_speed = 0.25;
  double overhead_seconds = 1.5;

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
};

/// Reads the fields present over the defaults, then validates.
/// @throw affmap::Error on an unknown key, a wrong type or an out-of-range value
PhysicsOptions physics_options_from_json(const nlohmann::json& json);

}  // namespace affmap::robot::sim
