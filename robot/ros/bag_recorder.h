#pragma once
/// @file
/// Records what a robot session over ROS shows affmap into a bag: the
/// cloud, image and joint-state topics, the Primitive action's goals and
/// results, tf and the headers of the clouds a run observed
/// (observed_topic()). BagRobot replays such a bag offline.

#include <cstdint>
#include <memory>
#include <string>

#include "robot/ros/ros_options.h"

namespace affmap::robot::ros {

class BagRecorder {
 public:
  /// Starts the node, opens `path` for writing and subscribes.
  /// @throw affmap::Error when the bag cannot be written or the master does not answer
  BagRecorder(const RosOptions& options, const std::string& path);
  ~BagRecorder();
  BagRecorder(const BagRecorder&) = delete;
  BagRecorder& operator=(const BagRecorder&) = delete;

  /// Messages written so far (thread-safe).
  struct Counts {
    std::uint64_t clouds = 0, images = 0, joint_states = 0, goals = 0, results = 0, tf = 0, observed = 0;
  };
  Counts counts() const;

  /// Unsubscribes and closes the bag (also done by the destructor).
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace affmap::robot::ros
