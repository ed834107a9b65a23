#pragma once
/// @file
/// The robot port: what the run needs from a robot, real or simulated.
/// Adapters: robot/sim (the built-in simulator), robot/ros (a PR2 over
/// ROS1), robot/replay (recorded scenes).

#include <memory>
#include <string>

#include "engine/core/action.h"
#include "engine/core/observation.h"

namespace affmap::robot {

class Robot {
 public:
  Robot() = default;
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;
  virtual ~Robot() = default;

  /// The current view of the scene: cloud in the camera frame, RGB image,
  /// gripper opening. Blocks until a fresh observation is available.
  /// @throw affmap::Error when the sensors do not answer in time
  virtual core::Observation observe() = 0;

  /// Applies a primitive at a target (camera frame). An unreachable target
  /// or a failed motion is an Outcome, not an exception.
  /// @throw affmap::Error when the robot cannot be commanded at all
  virtual core::Outcome execute(const core::Action& action) = 0;

  /// A short human-readable name ("sim", "ros", "replay").
  virtual std::string name() const = 0;
};

}  // namespace affmap::robot
