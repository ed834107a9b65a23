#include "robot/ros/ros_options.h"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::robot::ros {
namespace {

void require_positive(const char* name, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw Error(std::string("ros option ") + name + " must be a positive number of seconds, got " +
                std::to_string(value));
  }
}

void require_topic(const char* name, const std::string& value, bool may_be_empty) {
  if (value.empty() && may_be_empty) return;
  if (value.empty() || value.find(' ') != std::string::npos) {
    throw Error(std::string("ros option ") + name + " must be a ROS name without spaces, got \"" +
                value + "\"");
  }
}

}  // namespace

void RosOptions::validate() const {
  require_topic("node_name", node_name, false);
  require_topic("cloud_topic", cloud_topic, false);
  require_topic("image_topic", image_topic, true);
  require_topic("joint_states_topic", joint_states_topic, true);
  require_topic("action", action, false);
  require_topic("truth_topic", truth_topic, true);
  require_topic("base_frame", base_frame, false);
  require_topic("map_topic_prefix", map_topic_prefix, false);
  if (!joint_states_topic.empty() && gripper_joint.empty()) {
    throw Error("ros option gripper_joint must name a joint when joint_states_topic is set");
  }
  require_positive("master_timeout", master_timeout);
  require_positive("observe_timeout", observe_timeout);
  require_positive("truth_timeout", truth_timeout);
  require_positive("server_timeout", server_timeout);
  require_positive("action_timeout", action_timeout);
  require_positive("tf_timeout", tf_timeout);
  if (!(std::isfinite(settle_time) && settle_time >= 0.0)) {
    throw Error("ros option settle_time must be >= 0 seconds, got " + std::to_string(settle_time));
  }
  if (!(max_tilt >= 0.0 && max_tilt <= M_PI / 2)) {
    throw Error("ros option max_tilt must be in [0, pi/2] radians, got " + std::to_string(max_tilt));
  }
  if (!(roll_tolerance >= 0.0 && roll_tolerance <= M_PI)) {
    throw Error("ros option roll_tolerance must be in [0, pi] radians, got " +
                std::to_string(roll_tolerance));
  }
  if (!(approach_distance >= 0.0 && approach_distance <= 0.5)) {
    throw Error("ros option approach_distance must be in [0, 0.5] m, got " +
                std::to_string(approach_distance));
  }
  if (!(push_distance > 0.0 && push_distance <= 0.5)) {
    throw Error("ros option push_distance must be in (0, 0.5] m, got " + std::to_string(push_distance));
  }
}

RosOptions ros_options_from_json(const nlohmann::json& json, RosOptions o) {
  core::read_options(json, "ros",
                     {{"node_name", &o.node_name},
                      {"cloud_topic", &o.cloud_topic},
                      {"image_topic", &o.image_topic},
                      {"joint_states_topic", &o.joint_states_topic},
                      {"gripper_joint", &o.gripper_joint},
                      {"action", &o.action},
                      {"base_frame", &o.base_frame},
                      {"camera_frame", &o.camera_frame},
                      {"map_topic_prefix", &o.map_topic_prefix},
                      {"truth_topic", &o.truth_topic},
                      {"master_timeout", &o.master_timeout},
                      {"observe_timeout", &o.observe_timeout},
                      {"truth_timeout", &o.truth_timeout},
                      {"settle_time", &o.settle_time},
                      {"server_timeout", &o.server_timeout},
                      {"action_timeout", &o.action_timeout},
                      {"tf_timeout", &o.tf_timeout},
                      {"max_tilt", &o.max_tilt},
                      {"roll_tolerance", &o.roll_tolerance},
                      {"approach_distance", &o.approach_distance},
                      {"push_distance", &o.push_distance}});
  o.validate();
  return o;
}

RosOptions load_ros_options(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot open the ROS config " + path);
  nlohmann::json json;
  try {
    in >> json;
  } catch (const nlohmann::json::exception& e) {
    throw Error("the ROS config " + path + " is not JSON: " + e.what());
  }
  try {
    return ros_options_from_json(json);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
}

std::string default_ros_config_path() { return std::string(AFFMAP_ROS_CONFIGS_DIR) + "/pr2.json"; }

}  // namespace affmap::robot::ros
