#pragma once
/// @file
/// Which PR2 arm can reach a motion: the fingertip must stay within
/// [min_reach, max_reach] of the arm's shoulder at every waypoint.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/action.h"
#include "robot/sim/physics_options.h"

namespace affmap::robot::sim {

struct ArmChoice {
  /// left or right when reachable; automatic when not.
  core::Arm arm = core::Arm::automatic;
  /// Why not, naming the arm(s), the waypoint and the distance.
  std::string reason;
  bool reachable() const { return arm != core::Arm::automatic; }
};

class ArmModel {
 public:
  explicit ArmModel(const PhysicsOptions& options) : options_(options) {}

  /// The arm for a motion through `waypoints` (world frame). `automatic`
  /// takes the arm on the target's side (y ≥ 0: left), as the seed paper
  /// does, and the other one if that one cannot reach; an explicit arm is
  /// never swapped.
  ArmChoice choose(core::Arm requested, const Eigen::Vector3f& target,
                   const std::vector<Eigen::Vector3f>& waypoints) const;

  /// Shoulder of an arm (left or right), world frame.
  Eigen::Vector3f shoulder(core::Arm arm) const;

 private:
  /// Empty when every waypoint is in reach of `arm`, else why not.
  std::string out_of_reach(core::Arm arm, const std::vector<Eigen::Vector3f>& waypoints) const;

  PhysicsOptions options_;
};

}  // namespace affmap::robot::sim
