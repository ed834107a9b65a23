#pragma once
/// @file
/// Everything that configures a SimRobot besides its scene.

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "robot/sim/kinect_options.h"
#include "robot/sim/physics_options.h"

namespace affmap::robot::sim {

/// Where the ground truth of a supervoxel is asked (for the metrics only).
enum class TruthAt {
  /// At its points: it affords when most of its points do (the seed paper's
  /// measure, over labelled points), each point answered by its group's
  /// rollout (rollout_truth.h).
  points,
  /// At its centroid, where the robot aims: what the robot's own primitive
  /// aimed there does (RolloutTruth::push_at, lift_at; press: the cap the
  /// centroid lies on). The run asks it once the scene is segmented.
  targets,
};

/// "points" or "targets". @throw affmap::Error naming the text otherwise
TruthAt truth_at_from_string(const std::string& text);
const char* to_string(TruthAt at);

struct SimOptions {
  /// Seed of the sensor noise and of the physics' perturbations.
  std::uint64_t seed = 0;
  /// Real-time pacing: execute() sleeps pacing × the motion's simulated
  /// duration (0: as fast as the machine allows; 1: real time). [0, 10].
  double pacing = 0.0;
  /// Simulated time between two observe() calls, seconds (Kinect v2: 30 Hz).
  double frame_period = 1.0 / 30.0;
  /// Rollouts the ground truth may simulate per question once it has
  /// answered the first frame (which takes what it takes): answers about
  /// objects that did not move themselves, dropped because a neighbour
  /// moved, serve as they were until their turn comes. 0: no limit.
  /// Range [0, 100000].
  int truth_budget = 24;
  TruthAt truth_at = TruthAt::points;
  KinectOptions kinect;
  PhysicsOptions physics;

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
};

/// Keys: seed, pacing, frame_period, truth_budget, truth_at, kinect {…}, physics {…}.
/// @throw affmap::Error on an unknown key, a wrong type or an out-of-range value
SimOptions sim_options_from_json(const nlohmann::json& json);

}  // namespace affmap::robot::sim
