#pragma once
/// @file
/// Parameters of the simulated world's physics (MuJoCo), of the primitives
/// and of the PR2's arms and gripper (lengths in metres, forces in newtons,
/// angles in degrees, times in seconds of simulated time).

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

namespace affmap::robot::sim {

struct PhysicsOptions {
  // --- MuJoCo ---------------------------------------------------------------
  /// Integration step. Range [0.0005, 0.005].
  double timestep = 0.002;
  /// After an action (and after the experimenter's reset) the world is
  /// simulated until every object is at rest — no point of it faster than
  /// rest_speed — or for at most settle_seconds.
  double settle_seconds = 3.0;
  double rest_speed = 0.005;

  // --- The arm's end effectors -----------------------------------------------
  /// Radius of the fingertip (a capsule standing on it) that pushes and presses.
  double tip_radius = 0.01;
  /// The end effector follows each primitive's path through a position servo
  /// of this stiffness (N/m, critically damped) whose force is bounded: a PR2
  /// arm holds its rated 1.8 kg payload at full extension, about 18 N, so
  /// the fingertip pushes with at most push_force on each horizontal axis and
  /// the gripper lifts with at most lift_force (N). A heavy object stalls the
  /// push or the lift instead of being carried along.
  double servo_stiffness = 2000.0;
  double push_force = 20.0;
  double lift_force = 25.0;
  /// Largest opening of the PR2 gripper, the force its fingers close with
  /// (the PR2's is rated 80 N) and the friction of their pads.
  double gripper_max_opening = 0.086;
  double grip_force = 40.0;
  double finger_friction = 1.0;

  // --- Primitives --------------------------------------------------------------
  /// Distance of the approach pose before the target along the motion.
  double approach_distance = 0.08;
  /// How far past the target a push goes (shortened by quarters when the
  /// arm does not reach that far).
  double push_travel = 0.08;
  /// How far below a top-surface target the pushing tip travels (it is never
  /// lower than tip_radius above the fixed surface underneath).
  double push_depth = 0.015;
  /// Standard deviation of the arm's execution error: the whole path is
  /// offset sideways by a seeded draw of it.
  double push_scatter = 0.002;
  /// How far past the target a press goes.
  double press_depth = 0.012;
  /// Button caps slide on a spring of this stiffness (N/m) over at most
  /// button_travel; the switch closes when the cap has travelled
  /// press_activation (the screen then shows its active colour).
  double button_stiffness = 300.0;
  double button_travel = 0.006;
  double press_activation = 0.004;
  /// How far below the target the open fingers go before closing.
  double grasp_depth = 0.02;
  /// How high a lift raises the object before putting it back down.
  double lift_height = 0.10;

  // --- Arms ----------------------------------------------------------------------
  /// Shoulder (first joint) positions, world frame, and the reach of the
  /// fingertip from the shoulder.
  Eigen::Vector3d left_shoulder{-0.05, 0.188, 0.96};
  Eigen::Vector3d right_shoulder{-0.05, -0.188, 0.96};
  double min_reach = 0.25;
  double max_reach = 0.92;
  /// Fingertip speed along paths and the fixed time per primitive (planning,
  /// moving from and back to the arm's home pose).
  double arm_speed = 0.25;
  double overhead_seconds = 1.5;

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
};

/// Reads the fields present over the defaults, then validates.
/// @throw affmap::Error on an unknown key, a wrong type or an out-of-range value
PhysicsOptions physics_options_from_json(const nlohmann::json& json);

}  // namespace affmap::robot::sim
