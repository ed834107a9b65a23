#include "server/run/robot_factory.h"

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/perception/cloud_io.h"
#include "robot/replay/replay_robot.h"
#include "robot/ros/bag_robot.h"
#include "robot/ros/ros_options.h"
#include "robot/ros/ros_robot.h"
#include "robot/sim/scene_json.h"
#include "robot/sim/sim_robot.h"

namespace affmap::server {
namespace {

const nlohmann::json& sub(const nlohmann::json& settings, const char* key) {
  static const nlohmann::json empty = nlohmann::json::object();
  const auto it = settings.find(key);
  if (it == settings.end()) return empty;
  if (!it->is_object()) throw Error(std::string("robot.") + key + " must be an object");
  return *it;
}

BuiltRobot build_sim(const nlohmann::json& settings, const std::string& affordance,
                     std::uint64_t seed) {
  std::string scene = "kitchen";
  robot::sim::SimOptions options;
  for (const auto& [key, value] : settings.items()) {
    if (key == "scene") {
      if (!value.is_string()) throw Error("robot.sim.scene must be a string");
      scene = value.get<std::string>();
    } else if (key == "options") {
      try {
        options = robot::sim::sim_options_from_json(value);
      } catch (const Error& e) {
        throw Error(std::string("robot.sim.options: ") + e.what());
      }
    } else {
      throw Error("unknown key robot.sim." + key + " (expected scene, options)");
    }
  }
  options.seed = seed;
  // A name from configs/scenes, or a path to a scene file.
  const std::string path = robot::sim::scene_file(scene);
  auto sim = std::make_unique<robot::sim::SimRobot>(robot::sim::load_scene(path), options);
  robot::sim::SimRobot* truth_source = sim.get();
  if (affordance != "push" && affordance != "press" && affordance != "lift") {
    throw Error("the simulator knows the ground truth of push, press and lift, not " + affordance);
  }
  BuiltRobot built;
  built.truth = [truth_source, affordance](const core::Cloud& cloud, const std::vector<std::uint32_t>&) {
    return truth_source->ground_truth(affordance, cloud);
  };
  if (options.truth_at == robot::sim::TruthAt::targets) {
    built.target_truth = [truth_source, affordance](const std::vector<Eigen::Vector3f>& targets,
                                                    const std::vector<Eigen::Vector3f>& normals) {
      return truth_source->target_truth(affordance, targets, normals);
    };
  }
  built.objects = [truth_source](const core::Cloud& cloud) {
    PointObjects objects;
    for (const robot::sim::SceneObject& o : truth_source->scene().objects) objects.names.push_back(o.name);
    objects.per_point = truth_source->object_labels(cloud);
    return objects;
  };
  built.description = {{"kind", "sim"}, {"scene", path}, {"seed", seed}};
  if (built.target_truth) built.description["truth_at"] = robot::sim::to_string(options.truth_at);
  built.robot = std::move(sim);
  return built;
}

std::vector<std::string> pcd_files(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw Error("replay folder " + dir + " does not exist");
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".pcd") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw Error("replay folder " + dir + " has no .pcd file");
  return files;
}

BuiltRobot build_replay(const nlohmann::json& settings, std::string dir,
                        const std::string& affordance, std::uint64_t seed) {
  robot::replay::ReplayOptions options;
  options.seed = seed;
  std::vector<std::string> holdout;
  for (const auto& [key, value] : settings.items()) {
    if (key == "dir") {
      if (!value.is_string()) throw Error("robot.replay.dir must be a string");
      if (dir.empty()) dir = value.get<std::string>();
    } else if (key == "order") {
      const std::string order = value.is_string() ? value.get<std::string>() : "";
      if (order != "sequential" && order != "random") {
        throw Error("robot.replay.order must be \"sequential\" or \"random\"");
      }
      options.order = order == "random" ? robot::replay::ReplayOptions::Order::random
                                        : robot::replay::ReplayOptions::Order::sequential;
    } else if (key == "holdout") {
      if (!value.is_array()) throw Error("robot.replay.holdout must be an array of file names");
      for (const auto& name : value) {
        if (!name.is_string()) throw Error("robot.replay.holdout must be an array of file names");
        holdout.push_back(name.get<std::string>());
      }
    } else if (key == "push_distance" || key == "target_radius" || key == "reach") {
      if (!value.is_number()) throw Error("robot.replay." + key + " must be a number");
      const auto v = value.get<float>();
      (key == "push_distance" ? options.push_distance
                              : key == "target_radius" ? options.target_radius : options.reach) = v;
    } else {
      throw Error("unknown key robot.replay." + key +
                  " (expected dir, order, push_distance, target_radius, reach, holdout)");
    }
  }
  if (dir.empty()) throw Error("the replay robot needs a folder: --robot replay:DIR or robot.replay.dir");
  if (affordance != "push") throw Error("the replay robot replays push only, not " + affordance);
  std::vector<core::Cloud> scenes;
  std::vector<std::string> files;
  BuiltRobot built;
  for (const std::string& file : pcd_files(dir)) {
    const std::string name = std::filesystem::path(file).filename().string();
    if (std::find(holdout.begin(), holdout.end(), name) != holdout.end()) {
      built.held_out.push_back({name, engine::perception::load_cloud(file), {}});
    } else {
      files.push_back(file);
      scenes.push_back(engine::perception::load_cloud(file));
    }
  }
  if (built.held_out.size() != holdout.size()) {
    throw Error("robot.replay.holdout names a file that is not in " + dir);
  }
  auto replay = std::make_unique<robot::replay::ReplayRobot>(std::move(scenes), options);
  const robot::replay::ReplayRobot* source = replay.get();
  for (auto& h : built.held_out) h.truth = source->push_truth(h.cloud.labels);
  built.truth = [source](const core::Cloud&, const std::vector<std::uint32_t>& labels) {
    return source->push_truth(labels);
  };
  built.description = {{"kind", "replay"}, {"dir", dir}, {"files", files}, {"holdout", holdout},
                       {"seed", seed}};
  built.robot = std::move(replay);
  return built;
}

/// The ROS config file, with the experiment's robot.ros keys over it.
robot::ros::RosOptions ros_options(const nlohmann::json& settings, const std::string& path) {
  robot::ros::RosOptions options = robot::ros::load_ros_options(path);
  try {
    return robot::ros::ros_options_from_json(settings, options);
  } catch (const Error& e) {
    throw Error(std::string("robot.ros: ") + e.what());
  }
}

/// Replays a recorded session; no ground truth either.
BuiltRobot build_bag(const nlohmann::json& settings, const std::string& file) {
  const robot::ros::RosOptions options = ros_options(settings, robot::ros::default_ros_config_path());
  auto bag = std::make_unique<robot::ros::BagRobot>(file, options);
  BuiltRobot built;
  built.description = {{"kind", "bag"}, {"bag", file}, {"clouds", bag->cloud_count()},
                       {"goals", bag->goal_count()}, {"cloud_topic", options.cloud_topic}};
  built.robot = std::move(bag);
  return built;
}

/// Ground truth over ROS only from a truth_topic (the simulator's); without
/// one the run's metrics are null.
BuiltRobot build_ros(const nlohmann::json& settings, const std::string& config, const std::string& affordance) {
  const std::string path = config.empty() ? robot::ros::default_ros_config_path() : config;
  const robot::ros::RosOptions options = ros_options(settings, path);
  BuiltRobot built;
  auto ros = std::make_unique<robot::ros::RosRobot>(options);
  if (!options.truth_topic.empty()) {
    // The robot's truth topic (sim_pr2_node's), for the metrics only.
    const robot::ros::RosRobot* source = ros.get();
    built.truth = [source, affordance](const core::Cloud& cloud, const std::vector<std::uint32_t>&) {
      std::vector<std::uint8_t> truth = source->ground_truth(affordance);
      if (truth.size() != cloud.size()) {
        throw Error("the ground truth on the truth topic has " + std::to_string(truth.size()) +
                    " points, the cloud " + std::to_string(cloud.size()));
      }
      return truth;
    };
  }
  built.robot = std::move(ros);
  built.description = {{"kind", "ros"},          {"config", path},
                       {"cloud_topic", options.cloud_topic}, {"action", options.action},
                       {"base_frame", options.base_frame}, {"truth_topic", options.truth_topic},
                       {"overrides", settings}};
  return built;
}

}  // namespace

RobotChoice parse_robot_choice(const std::string& text) {
  if (text == "sim") return {RobotChoice::Kind::sim, ""};
  if (text == "replay") return {RobotChoice::Kind::replay, ""};
  if (text.rfind("replay:", 0) == 0 && text.size() > 7) return {RobotChoice::Kind::replay, text.substr(7)};
  if (text == "ros") return {RobotChoice::Kind::ros, ""};
  if (text.rfind("ros:", 0) == 0 && text.size() > 4) return {RobotChoice::Kind::ros, text.substr(4)};
  if (text.rfind("bag:", 0) == 0 && text.size() > 4) return {RobotChoice::Kind::bag, text.substr(4)};
  throw Error("robot must be \"sim\", \"replay\", \"replay:DIR\", \"ros\", \"ros:CONFIG\" or \"bag:FILE\", got \"" +
              text + "\"");
}

std::string to_string(const RobotChoice& choice) {
  if (choice.kind == RobotChoice::Kind::sim) return "sim";
  if (choice.kind == RobotChoice::Kind::bag) return "bag:" + choice.path;
  const std::string kind = choice.kind == RobotChoice::Kind::ros ? "ros" : "replay";
  return choice.path.empty() ? kind : kind + ":" + choice.path;
}

BuiltRobot build_robot(const RobotChoice& choice, const nlohmann::json& settings,
                       const std::string& affordance, std::uint64_t seed) {
  if (!settings.is_object()) throw Error("robot must be an object");
  for (const auto& [key, value] : settings.items()) {
    if (key != "sim" && key != "replay" && key != "ros") {
      throw Error("unknown key robot." + key + " (expected sim, replay, ros)");
    }
  }
  if (choice.kind == RobotChoice::Kind::sim) return build_sim(sub(settings, "sim"), affordance, seed);
  if (choice.kind == RobotChoice::Kind::ros) return build_ros(sub(settings, "ros"), choice.path, affordance);
  if (choice.kind == RobotChoice::Kind::bag) return build_bag(sub(settings, "ros"), choice.path);
  return build_replay(sub(settings, "replay"), choice.path, affordance, seed);
}

}  // namespace affmap::server
