#pragma once
/// @file
/// Builds the robot a run asks for, with its ground-truth side door.
///
/// The experiment's "robot" section holds each adapter's settings:
///   "robot": {
///     "sim":    {"scene": "kitchen" | "path/to/scene.json", "options": {SimOptions}},
///     "replay": {"dir": "path/to/pcds", "order": "sequential"|"random",
///                "push_distance": 0.05, "target_radius": 0.015, "reach": 1.6,
///                "holdout": ["learn33.pcd", ...]}   // never acted on: evaluation only
///     "ros":    {RosOptions keys}   // override the ROS config file's (robot/ros/ros_options.h)
///   }
/// and the command line picks one: "sim", "replay[:DIR]", "ros[:CONFIG]"
/// (CONFIG: a RosOptions file, default configs/ros/pr2.json) or "bag:FILE"
/// (a session recorded by `affmap bag record`, replayed with robot.ros's
/// topics; the config and seed of the recorded run reproduce its choices).

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "robot/robot.h"
#include "server/run/run.h"

namespace affmap::server {

struct RobotChoice {
  enum class Kind { sim, replay, ros, bag };
  Kind kind = Kind::sim;
  /// replay: the folder of PCD files (overrides robot.replay.dir);
  /// ros: the RosOptions file (empty: configs/ros/pr2.json); bag: the bag file.
  std::string path;
};

/// "sim", "replay", "replay:DIR", "ros", "ros:CONFIG" or "bag:FILE".
/// @throw affmap::Error naming the text otherwise
RobotChoice parse_robot_choice(const std::string& text);
/// The text parse_robot_choice() reads back.
std::string to_string(const RobotChoice& choice);

struct BuiltRobot {
  std::unique_ptr<robot::Robot> robot;
  /// Ground truth of `affordance` on observed clouds (metrics only).
  TruthFunction truth;
  /// The same at the robot's targets, when the metrics are to ask it there
  /// (the simulator's `truth_at` "targets"; empty otherwise).
  TargetTruthFunction target_truth;
  /// The object each observed point lies on (simulator only; may be empty).
  ObjectFunction objects;
  /// What was built, for run.json (scene name, files, seed...).
  nlohmann::json description;
  /// Recorded scenes kept out of the robot for evaluation, with the
  /// per-point truth of the affordance (replay "holdout").
  struct HeldOut {
    std::string name;
    core::Cloud cloud;
    std::vector<std::uint8_t> truth;
  };
  std::vector<HeldOut> held_out;
};

/// @param settings the experiment's "robot" section
/// @param affordance the run's affordance name (for ground truth)
/// @param seed the robot's seed (sensor noise, physics, replay order)
/// @throw affmap::Error on unknown keys, missing files or bad values, naming them
BuiltRobot build_robot(const RobotChoice& choice, const nlohmann::json& settings,
                       const std::string& affordance, std::uint64_t seed);

}  // namespace affmap::server
