#pragma once
/// @file
/// A robot session over ROS replayed offline from a bag (affmap bag record):
/// the clouds the run observed are served again, in order, and each action is
/// answered with the recorded result of the goal that was sent at that point,
/// so the session's scenes are segmented, described and scored anew — with
/// the same experiment config and seed, the explorer makes the same choices.

#include <memory>
#include <string>

#include "robot/robot.h"
#include "robot/ros/ros_options.h"

namespace affmap::robot::ros {

/// Topics as in `options` (the config the session was recorded with).
/// Not thread-safe: one run's worker thread owns it.
class BagRobot final : public Robot {
 public:
  /// @param target_tolerance metres between the asked target and the recorded
  ///        goal's (in base_frame) within which the recorded result answers
  /// @throw affmap::Error when the bag cannot be read or holds no cloud on
  ///        options.cloud_topic
  BagRobot(const std::string& path, const RosOptions& options, double target_tolerance = 0.01);
  ~BagRobot() override;

  /// The cloud the recorded run observed next (by its header on
  /// observed_topic()); a bag without those headers: the last cloud before
  /// the next recorded goal, or after an action the first cloud stamped
  /// settle_time after its result. Image nearest in time; gripper from the
  /// last joint state naming gripper_joint.
  /// @throw affmap::Error when the recording has no further cloud, or tf
  ///        (recorded) has no base_frame ← camera transform
  core::Observation observe() override;

  /// The recorded result of the next recorded goal, when that goal has the
  /// same primitive and its target lies within target_tolerance of this
  /// action's (turned into base_frame with the recorded tf); otherwise a
  /// failed outcome saying how far apart they are.
  /// @throw affmap::Error when the recording has no further goal, or before any observe()
  core::Outcome execute(const core::Action& action) override;

  std::string name() const override { return "bag"; }

  /// {"observations": n, "actions": n}: where the replay is.
  nlohmann::json state() const override;
  /// @throw affmap::Error on a malformed state or one beyond the recording
  void restore_state(const nlohmann::json& state) override;

  std::size_t cloud_count() const;
  std::size_t goal_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace affmap::robot::ros
