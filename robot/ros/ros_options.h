#pragma once
/// @file
/// Everything that connects affmap to a robot over ROS1: topics, frames,
/// timeouts and the primitive's motion constraints (configs/ros/pr2.json).

#include <string>

#include <nlohmann/json_fwd.hpp>

namespace affmap::robot::ros {

struct RosOptions {
  /// Name of affmap's node (made unique with a suffix).
  std::string node_name = "affmap";
  /// sensor_msgs/PointCloud2 of the head camera (the Kinect v2 bridge's qhd cloud).
  std::string cloud_topic = "/kinect2/qhd/points";
  /// sensor_msgs/Image of the same camera (screen-colour detector); empty: none.
  std::string image_topic = "/kinect2/qhd/image_color_rect";
  /// sensor_msgs/JointState carrying the gripper; empty: none.
  std::string joint_states_topic = "/joint_states";
  /// Joint whose position is the gripper opening in metres (PR2: r_gripper_joint).
  std::string gripper_joint = "r_gripper_joint";
  /// The affmap_msgs/Primitive action server.
  std::string action = "/affmap/primitive";
  /// Frame the action's goals are expressed in (base_link or odom_combined).
  std::string base_frame = "base_link";
  /// Camera frame expected on the clouds; empty: whatever header.frame_id says.
  std::string camera_frame;
  /// Ground truth for the metrics only, never for the learner: a
  /// PointCloud2 of uint8 fields push, press, lift, one point per cloud
  /// point, stamped as its cloud (sim_pr2_node publishes it; a real robot
  /// has none). Empty: no truth, the metrics are null.
  std::string truth_topic;
  /// Prefix of the topics the maps are published on for RViz.
  std::string map_topic_prefix = "/affmap";

  /// Seconds to wait for the master at start-up.
  double master_timeout = 5.0;
  /// Seconds observe() waits for a cloud newer than the last action's end.
  double observe_timeout = 5.0;
  /// Seconds observe() then waits for that cloud's truth on truth_topic. The
  /// simulator's first truth of a scene is MuJoCo rollouts of every object
  /// (seconds to tens of seconds); later ones are mostly remembered.
  double truth_timeout = 120.0;
  /// Seconds after an action's end before a cloud counts as showing its effect.
  double settle_time = 0.5;
  /// Seconds for the action server to appear before a goal.
  double server_timeout = 5.0;
  /// Seconds for a goal's result; then it is cancelled and the outcome is failed.
  double action_timeout = 60.0;
  /// Seconds to wait for a tf transform between the camera and the base frame.
  double tf_timeout = 1.0;

  /// Motion constraints sent with each goal (see Primitive.action).
  double max_tilt = 0.35;
  double roll_tolerance = 3.14159265358979;
  double approach_distance = 0.08;
  double push_distance = 0.05;

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
};

/// Keys as the fields above; values override `base`.
/// @throw affmap::Error on an unknown key (named), a wrong type or a bad value
RosOptions ros_options_from_json(const nlohmann::json& json, RosOptions base = {});

/// Reads a RosOptions file (JSON object).
/// @throw affmap::Error when the file is missing, not JSON, or has a bad key
RosOptions load_ros_options(const std::string& path);

/// configs/ros/pr2.json of this source tree.
std::string default_ros_config_path();

}  // namespace affmap::robot::ros
