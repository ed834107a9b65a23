// sim_pr2_node: the built-in simulator served over ROS1 as a PR2 would be —
// the head Kinect's cloud and image, the joint states, base_link → camera on
// tf, and the affmap_msgs/Primitive action. The contract it meets is the one a
// real PR2's primitive server must meet: robot/ros/README.md.

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <actionlib/server/simple_action_server.h>
#include <affmap_msgs/PrimitiveAction.h>
#include <geometry_msgs/TransformStamped.h>
#include <nlohmann/json.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "engine/core/error.h"
#include "robot/ros/message_conversion.h"
#include "robot/ros/ros_options.h"
#include "robot/sim/physics.h"
#include "robot/sim/sim_robot.h"

namespace {

using namespace affmap;
using Server = actionlib::SimpleActionServer<affmap_msgs::PrimitiveAction>;

struct NodeArgs {
  std::string config;
  std::string scene = "kitchen";
  std::string sim_options;
  std::uint64_t seed = 0;
  double pacing = -1.0;
  double cloud_rate = 30.0;
  double image_rate = 10.0;
  double joint_rate = 20.0;
  std::string camera_frame = "kinect2_rgb_optical_frame";
  /// Affordances whose ground truth goes on the truth topic: each is
  /// simulated (MuJoCo rollouts) for the frames that follow a change, so
  /// publish only what a run measures.
  std::vector<std::string> truth{"push", "press", "lift"};
};

/// The simulator and its lock: the publishing loop and the action server's
/// thread both use it (SimRobot is not thread-safe).
struct Sim {
  std::mutex mutex;  // guards robot's use (but for next_view(), which may run beside execute())
  std::unique_ptr<robot::sim::SimRobot> robot;
  /// The gripper's opening after the last primitive (the joint timer reads it
  /// while a primitive runs).
  std::atomic<double> opening{0.0};
  /// While a paced primitive runs (the action server's thread holds `mutex`
  /// through execute()), the publishing loop streams the motion from
  /// next_view() instead of observing.
  std::atomic<bool> moving{false};
  /// The newest view shown before the motion began (set with moving): views
  /// after it only, never a frame left over from an earlier motion.
  std::atomic<std::uint64_t> motion_from{0};
  /// Held while the loop publishes a view of the motion: the goal's result
  /// waits for it, so that every such cloud is stamped before the action
  /// ends and none is taken for the observation after it.
  std::mutex view_mutex;
};

/// Marks the primitive's motion (Sim::moving) for its scope, under
/// Sim::mutex; at its end waits for a view being published.
class Moving {
 public:
  explicit Moving(Sim& sim) : sim_(sim) {
    sim_.motion_from = sim_.robot->shown_sequence();
    sim_.moving = true;
  }
  ~Moving() {
    sim_.moving = false;
    const std::lock_guard<std::mutex> fence(sim_.view_mutex);
  }
  Moving(const Moving&) = delete;
  Moving& operator=(const Moving&) = delete;

 private:
  Sim& sim_;
};

/// Sim::mutex for the publishing loop, unless a paced motion holds it (then
/// the lock returned does not own it, and the loop streams the motion
/// instead of waiting for its end).
std::unique_lock<std::mutex> lock_unless_moving(Sim& sim) {
  if (!sim.robot->streams_views()) return std::unique_lock<std::mutex>(sim.mutex);  // an instant motion: wait
  std::unique_lock<std::mutex> lock(sim.mutex, std::defer_lock);
  while (!lock.try_lock()) {
    if (sim.moving) return lock;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return lock;
}

geometry_msgs::TransformStamped camera_transform(const Eigen::Isometry3f& world_from_camera,
                                                 const std::string& base, const std::string& camera) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time::now();
  t.header.frame_id = base;
  t.child_frame_id = camera;
  const Eigen::Quaternionf q(world_from_camera.linear());
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  t.transform.translation.x = world_from_camera.translation().x();
  t.transform.translation.y = world_from_camera.translation().y();
  t.transform.translation.z = world_from_camera.translation().z();
  return t;
}

affmap_msgs::PrimitiveResult failed(const std::string& reason) {
  affmap_msgs::PrimitiveResult r;
  r.status = affmap_msgs::PrimitiveResult::FAILED;
  r.reason = reason;
  r.arm = "automatic";
  r.gripper_opening = NAN;
  r.shortfall = NAN;
  return r;
}

/// Serves one goal on the action server's thread.
void serve_goal(Sim& sim, Server& server, const robot::ros::RosOptions& ros_options,
                const std::string& camera_frame, const affmap_msgs::PrimitiveGoalConstPtr& goal) {
  core::Action action;
  try {
    action.primitive = core::parse_primitive(goal->primitive);
    action.arm = core::parse_arm(goal->arm.empty() ? "automatic" : goal->arm);
  } catch (const Error& e) {
    server.setAborted(failed(e.what()), e.what());
    return;
  }
  const std::string frame = goal->target.header.frame_id;
  if (frame != ros_options.base_frame && frame != camera_frame) {
    const std::string reason = "target frame \"" + frame + "\" is neither " + ros_options.base_frame +
                               " nor " + camera_frame;
    server.setAborted(failed(reason), reason);
    return;
  }
  if (goal->normal.header.frame_id != frame) {
    const std::string reason = "normal frame \"" + goal->normal.header.frame_id + "\" differs from target frame \"" +
                               frame + "\"";
    server.setAborted(failed(reason), reason);
    return;
  }
  affmap_msgs::PrimitiveFeedback feedback;
  feedback.phase = "planning";
  server.publishFeedback(feedback);
  affmap_msgs::PrimitiveResult result;
  std::optional<std::string> error;  // answered after the motion's scope, like a result
  {
    const std::lock_guard<std::mutex> lock(sim.mutex);
    const Moving moving(sim);
    const Eigen::Isometry3f camera_from_base = sim.robot->world_from_camera().inverse();
    const Eigen::Vector3f p(goal->target.point.x, goal->target.point.y, goal->target.point.z);
    const Eigen::Vector3f n(goal->normal.vector.x, goal->normal.vector.y, goal->normal.vector.z);
    action.target = frame == camera_frame ? p : Eigen::Vector3f(camera_from_base * p);
    action.normal = frame == camera_frame ? n : Eigen::Vector3f(camera_from_base.linear() * n);
    feedback.phase = "approach";
    server.publishFeedback(feedback);
    try {
      const core::Outcome outcome = sim.robot->execute(action);
      sim.opening = sim.robot->last_effect().outcome.gripper_opening.value_or(0.0);
      ROS_INFO("%s", robot::sim::to_string(action.primitive, sim.robot->last_effect()).c_str());
      result.status = outcome.status == core::OutcomeStatus::executed      ? affmap_msgs::PrimitiveResult::EXECUTED
                      : outcome.status == core::OutcomeStatus::unreachable ? affmap_msgs::PrimitiveResult::UNREACHABLE
                                                                           : affmap_msgs::PrimitiveResult::FAILED;
      result.reason = outcome.reason;
      result.arm = std::string(core::to_string(outcome.arm));
      result.gripper_opening = outcome.gripper_opening ? *outcome.gripper_opening : NAN;
      result.shortfall = outcome.shortfall ? *outcome.shortfall : NAN;
      result.duration = outcome.duration;
    } catch (const Error& e) {
      error = e.what();
    }
  }
  if (error) {
    server.setAborted(failed(*error), *error);
    return;
  }
  feedback.phase = "retreat";
  server.publishFeedback(feedback);
  if (server.isPreemptRequested()) {
    server.setPreempted(result, "cancelled; the primitive had already run");
  } else {
    server.setSucceeded(result);
  }
}

/// Renders and publishes at cloud_rate (image at image_rate) until shutdown.
void publish_frames(Sim& sim, const NodeArgs& args, const robot::ros::RosOptions& ros_options,
                    ros::NodeHandle& nh) {
  ros::Publisher cloud_pub = nh.advertise<sensor_msgs::PointCloud2>(ros_options.cloud_topic, 1);
  // Ground truth for the metrics only (truth_topic), on a topic of its own:
  // the learner's observations never carry it.
  ros::Publisher truth_pub;
  if (!ros_options.truth_topic.empty()) {
    truth_pub = nh.advertise<sensor_msgs::PointCloud2>(ros_options.truth_topic, 4);
  }
  ros::Publisher image_pub;
  if (!ros_options.image_topic.empty()) {
    image_pub = nh.advertise<sensor_msgs::Image>(ros_options.image_topic, 1);
  }
  ros::WallRate rate(args.cloud_rate);
  ros::WallTime last_image;
  std::uint64_t last_view = 0;
  while (ros::ok()) {
    // A paced primitive's motion, as the camera sees it (cloud only; the
    // image and the truth come again with the next observation).
    if (sim.moving && sim.robot->streams_views()) {
      std::unique_lock<std::mutex> viewing(sim.view_mutex);
      if (sim.moving) {
        if (auto view = sim.robot->next_view(std::max(last_view, sim.motion_from.load()), 1.0 / args.cloud_rate)) {
          last_view = view->sequence;
          if (cloud_pub.getNumSubscribers() > 0) {
            core::Cloud& cloud = view->observation.cloud;
            cloud.frame_id = args.camera_frame;
            sensor_msgs::PointCloud2 message = robot::ros::cloud_to_message(cloud);
            message.header.stamp = ros::Time::now();
            cloud_pub.publish(message);
          }
        }
        viewing.unlock();
        rate.sleep();
        continue;
      }
    }
    core::Observation observation;
    ros::Time stamp;
    const bool with_truth = truth_pub && truth_pub.getNumSubscribers() > 0;
    {
      const std::unique_lock<std::mutex> lock = lock_unless_moving(sim);
      if (!lock.owns_lock()) continue;  // a motion began meanwhile
      stamp = ros::Time::now();
      observation = sim.robot->observe();
    }
    if (cloud_pub.getNumSubscribers() > 0) {
      core::Cloud cloud = observation.cloud;
      cloud.frame_id = args.camera_frame;
      sensor_msgs::PointCloud2 message = robot::ros::cloud_to_message(cloud);
      message.header.stamp = stamp;
      cloud_pub.publish(message);
    }
    const ros::WallTime now = ros::WallTime::now();
    if (image_pub && observation.rgb && (now - last_image).toSec() >= 1.0 / args.image_rate) {
      sensor_msgs::Image image = robot::ros::image_to_message(*observation.rgb);
      image.header.stamp = stamp;
      image.header.frame_id = args.camera_frame;
      image_pub.publish(image);
      last_image = now;
    }
    // The truth after the cloud: simulating it must not hold the cloud back
    // (a run waits for the cloud and then for its truth, matched by stamp).
    if (with_truth) {
      robot::ros::TruthFields fields;
      {
        const std::unique_lock<std::mutex> lock = lock_unless_moving(sim);
        if (!lock.owns_lock()) continue;  // that cloud goes without its truth (no run observes it)
        for (const std::string& affordance : args.truth) {
          fields.emplace_back(affordance, sim.robot->ground_truth(affordance, observation.cloud));
        }
      }
      sensor_msgs::PointCloud2 truth =
          robot::ros::truth_to_message(observation.cloud.width, observation.cloud.height, fields);
      truth.header.stamp = stamp;
      truth.header.frame_id = args.camera_frame;
      truth_pub.publish(truth);
    }
    rate.sleep();
  }
}

int run(const NodeArgs& args) {
  robot::ros::RosOptions ros_options =
      robot::ros::load_ros_options(args.config.empty() ? robot::ros::default_ros_config_path() : args.config);
  robot::sim::SimOptions sim_options;
  if (!args.sim_options.empty()) {
    std::ifstream in(args.sim_options);
    if (!in) throw Error("cannot open --sim-options " + args.sim_options);
    sim_options = robot::sim::sim_options_from_json(nlohmann::json::parse(in));
    if (sim_options.truth_at != robot::sim::TruthAt::points) {
      throw Error("--sim-options: truth_at \"targets\" needs the run's supervoxels, which the node does not "
                  "have; its truth topic carries the per-point truth (truth_at \"points\")");
    }
  }
  sim_options.seed = args.seed;
  if (args.pacing >= 0.0) sim_options.pacing = args.pacing;
  Sim sim;
  sim.robot = robot::sim::make_sim_robot(args.scene, sim_options);

  ros::NodeHandle nh;
  tf2_ros::StaticTransformBroadcaster tf;
  tf.sendTransform(camera_transform(sim.robot->world_from_camera(), ros_options.base_frame, args.camera_frame));

  ros::Publisher joint_pub;
  ros::WallTimer joint_timer;
  if (!ros_options.joint_states_topic.empty()) {
    joint_pub = nh.advertise<sensor_msgs::JointState>(ros_options.joint_states_topic, 10);
    joint_timer = nh.createWallTimer(ros::WallDuration(1.0 / args.joint_rate), [&](const ros::WallTimerEvent&) {
      sensor_msgs::JointState joints;
      joints.header.stamp = ros::Time::now();
      joints.name = {ros_options.gripper_joint};
      joints.position = {sim.opening.load()};
      joint_pub.publish(joints);
    });
  }
  Server server(nh, ros_options.action,
                [&](const affmap_msgs::PrimitiveGoalConstPtr& goal) {
                  serve_goal(sim, server, ros_options, args.camera_frame, goal);
                },
                false);
  server.start();
  ros::AsyncSpinner spinner(2);  // timers and the action server's callbacks
  spinner.start();
  ROS_INFO("sim_pr2_node: scene %s, cloud %s at %.1f Hz in %s, action %s", args.scene.c_str(),
           ros_options.cloud_topic.c_str(), args.cloud_rate, args.camera_frame.c_str(),
           ros_options.action.c_str());
  publish_frames(sim, args, ros_options, nh);
  spinner.stop();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // A rendered cloud and its message are megabytes, 30 times a second: keep
  // such blocks in the heap instead of mapping fresh pages for each (as affmap
  // itself does, server/main.cpp).
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  ros::init(argc, argv, "sim_pr2_node");  // takes ROS remappings (__name:=, topic:=...) off argv
  CLI::App app{"sim_pr2_node: affmap's simulated PR2 served over ROS1 (see robot/ros/README.md)"};
  NodeArgs args;
  app.add_option("--config", args.config, "topics, frames and action name (default configs/ros/pr2.json)");
  app.add_option("--scene", args.scene, "scene name (configs/scenes) or path")->capture_default_str();
  app.add_option("--sim-options", args.sim_options, "SimOptions JSON file (kinect, physics, pacing...)");
  app.add_option("--seed", args.seed, "seed of the sensor noise and physics")->capture_default_str();
  app.add_option("--pacing", args.pacing, "real-time factor of the primitives (0: instant; 1: real time)")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--cloud-rate", args.cloud_rate, "Hz")->check(CLI::Range(0.1, 120.0))->capture_default_str();
  app.add_option("--image-rate", args.image_rate, "Hz")->check(CLI::Range(0.1, 120.0))->capture_default_str();
  app.add_option("--joint-rate", args.joint_rate, "Hz")->check(CLI::Range(0.1, 1000.0))->capture_default_str();
  app.add_option("--camera-frame", args.camera_frame, "frame of the cloud and image")->capture_default_str();
  app.add_option("--truth", args.truth, "affordances whose ground truth goes on the truth topic (push, press, lift)")
      ->delimiter(',')
      ->check(CLI::IsMember({"push", "press", "lift"}))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
    return run(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const Error& e) {
    std::fprintf(stderr, "sim_pr2_node: error: %s\n", e.what());
    return 1;
  }
}
