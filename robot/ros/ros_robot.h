#pragma once
/// @file
/// A robot over ROS1: the PR2 with its head Kinect v2 (or sim_pr2_node).
/// Contract (topics, frames, action): robot/ros/README.md.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "robot/robot.h"
#include "robot/ros/ros_options.h"

namespace affmap::robot::ros {

/// Threads: observe() and execute() are called by one run's worker thread;
/// the ROS callbacks run on the robot's own spinner thread and only replace
/// the latest message of each topic (one cloud, one image, one joint state
/// are held at most: a slow run skips clouds, it never queues them);
/// cancel(), next_view() and stats() may be called from any thread.
class RosRobot final : public Robot {
 public:
  /// Starts the node (ros_node.h), subscribes and connects the action client.
  /// @throw affmap::Error when the options do not validate or the master does not answer
  explicit RosRobot(const RosOptions& options);
  ~RosRobot() override;

  /// The latest cloud stamped at least settle_time after the end of the last
  /// action (camera frame as received), the latest image so stamped when
  /// image_topic is set, and the gripper joint's position when a joint state
  /// naming it has arrived. Also looks up base_frame ← cloud frame at the
  /// cloud's stamp, for the next execute(), and publishes the cloud's header
  /// on observed_topic().
  /// @throw affmap::Error when nothing fresh arrives within observe_timeout,
  ///        when the cloud is rejected (naming the field), when the camera
  ///        frame is not the configured one, or when tf has no transform
  core::Observation observe() override;

  /// Sends an affmap_msgs/Primitive goal (target and normal turned from the
  /// last observation's camera frame into base_frame) and waits up to
  /// action_timeout; on timeout the goal is cancelled and the outcome is
  /// failed. An aborted or rejected goal is failed too, with the server's reason.
  /// @throw affmap::Error when no action server appears within server_timeout,
  ///        or when execute() comes before any observe()
  core::Outcome execute(const core::Action& action) override;

  /// The camera's stream: every cloud on cloud_topic is a view.
  bool streams_views() const override { return true; }
  /// The latest cloud received after view `after` (its sequence number is
  /// the count of clouds received), converted on the calling thread; the
  /// gripper opening of the latest joint state, if any.
  /// @throw affmap::Error when the cloud is rejected (naming the field)
  std::optional<View> next_view(std::uint64_t after, double timeout_seconds) override;

  std::string name() const override { return "ros"; }
  /// Sleeps `seconds` of wall time (the robot holds still; the next
  /// observe() takes a fresh cloud).
  bool wait(double seconds) override;

  /// Ground truth of `affordance` on the last observed cloud, one value per
  /// point, from truth_topic (metrics only: it never enters an Observation).
  /// @throw affmap::Error when truth_topic is not set or before any observe()
  std::vector<std::uint8_t> ground_truth(const std::string& affordance) const;

  /// Cancels the goal in flight, if any (pause or stop of the run); its
  /// execute() returns a failed outcome.
  void cancel() override;

  struct Stats {
    /// Messages delivered by ROS (each replaced the previous one).
    std::uint64_t clouds_received = 0;
    std::uint64_t images_received = 0;
    std::uint64_t joint_states_received = 0;
    /// Clouds observe() converted (the others were skipped unconverted).
    std::uint64_t clouds_observed = 0;
  };
  Stats stats() const;

  const RosOptions& options() const { return options_; }

 private:
  struct Impl;
  RosOptions options_;
  std::unique_ptr<Impl> impl_;
};

/// PREFIX/observed (std_msgs/Header): RosRobot publishes there the header of
/// each cloud observe() returned, so that a recording (affmap bag record)
/// tells which clouds the run saw; BagRobot replays exactly those.
std::string observed_topic(const RosOptions& options);

}  // namespace affmap::robot::ros
