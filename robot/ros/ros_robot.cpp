#include "robot/ros/ros_robot.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include <Eigen/Geometry>
#include <actionlib/client/simple_action_client.h>
#include <affmap_msgs/PrimitiveAction.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "engine/core/error.h"
#include "robot/ros/message_conversion.h"
#include "robot/ros/ros_node.h"

namespace affmap::robot::ros {
namespace {

using Client = actionlib::SimpleActionClient<affmap_msgs::PrimitiveAction>;

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f s", s);
  return text;
}

Eigen::Isometry3f to_eigen(const geometry_msgs::Transform& t) {
  Eigen::Isometry3f out = Eigen::Isometry3f::Identity();
  out.linear() = Eigen::Quaternionf(static_cast<float>(t.rotation.w), static_cast<float>(t.rotation.x),
                                    static_cast<float>(t.rotation.y), static_cast<float>(t.rotation.z))
                     .normalized()
                     .toRotationMatrix();
  out.translation() = Eigen::Vector3f(static_cast<float>(t.translation.x),
                                      static_cast<float>(t.translation.y),
                                      static_cast<float>(t.translation.z));
  return out;
}

}  // namespace

struct RosRobot::Impl {
  explicit Impl(const RosOptions& o) : options(o), client(nh, o.action, false) {}

  const RosOptions& options;
  ::ros::CallbackQueue queue;  // this robot's callbacks, served by `spinner`
  ::ros::NodeHandle nh = [this] {
    ::ros::NodeHandle h;
    h.setCallbackQueue(&queue);
    return h;
  }();
  Client client;
  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener tf_listener{tf_buffer};  // spins its own thread
  ::ros::Subscriber cloud_sub, image_sub, joint_sub, truth_sub;
  ::ros::Publisher observed_pub;  // the header of each cloud observe() took
  ::ros::AsyncSpinner spinner{1, &queue};

  // Written by the spinner thread, read by the worker: guarded by mutex.
  mutable std::mutex mutex;
  std::condition_variable fresh;
  sensor_msgs::PointCloud2ConstPtr cloud;
  sensor_msgs::ImageConstPtr image;
  sensor_msgs::JointStateConstPtr joints;
  std::deque<sensor_msgs::PointCloud2ConstPtr> truths;  // the last few, matched to clouds by stamp
  Stats stats;

  // Worker thread only.
  ::ros::Time last_action_end;  // zero: no action yet
  bool have_observation = false;
  Eigen::Isometry3f base_from_camera = Eigen::Isometry3f::Identity();
  sensor_msgs::PointCloud2ConstPtr truth;  // of the last observation (metrics only)
  std::atomic<bool> goal_active{false};

  void on_truth(const sensor_msgs::PointCloud2ConstPtr& m) {
    {
      const std::lock_guard<std::mutex> lock(mutex);
      truths.push_back(m);
      if (truths.size() > 4) truths.pop_front();
    }
    fresh.notify_all();
  }

  void on_cloud(const sensor_msgs::PointCloud2ConstPtr& m) {
    {
      const std::lock_guard<std::mutex> lock(mutex);
      cloud = m;
      ++stats.clouds_received;
    }
    fresh.notify_all();
  }
  void on_image(const sensor_msgs::ImageConstPtr& m) {
    {
      const std::lock_guard<std::mutex> lock(mutex);
      image = m;
      ++stats.images_received;
    }
    fresh.notify_all();
  }
  void on_joints(const sensor_msgs::JointStateConstPtr& m) {
    const std::lock_guard<std::mutex> lock(mutex);
    // A PR2 publishes several JointState sources on one topic: keep the one
    // that names the gripper joint.
    if (std::find(m->name.begin(), m->name.end(), options.gripper_joint) == m->name.end()) return;
    joints = m;
    ++stats.joint_states_received;
    fresh.notify_all();
  }
};

RosRobot::RosRobot(const RosOptions& options) : options_(options) {
  options_.validate();
  start_node(options_.node_name, options_.master_timeout);
  impl_ = std::make_unique<Impl>(options_);
  Impl& i = *impl_;
  const auto hints = ::ros::TransportHints().tcpNoDelay();
  // Queue size 1 on both ends: roscpp drops older messages, the callback keeps the latest.
  i.cloud_sub = i.nh.subscribe(options_.cloud_topic, 1, &Impl::on_cloud, &i, hints);
  if (!options_.image_topic.empty()) {
    i.image_sub = i.nh.subscribe(options_.image_topic, 1, &Impl::on_image, &i, hints);
  }
  if (!options_.joint_states_topic.empty()) {
    i.joint_sub = i.nh.subscribe(options_.joint_states_topic, 10, &Impl::on_joints, &i, hints);
  }
  // Latched, so a recorder that connects late still gets the latest.
  if (!options_.truth_topic.empty()) {
    i.truth_sub = i.nh.subscribe(options_.truth_topic, 4, &Impl::on_truth, &i, hints);
  }
  i.observed_pub = i.nh.advertise<std_msgs::Header>(observed_topic(options_), 10, true);
  i.spinner.start();
}

RosRobot::~RosRobot() {
  if (!impl_) return;
  impl_->spinner.stop();
  impl_->cloud_sub.shutdown();
  impl_->image_sub.shutdown();
  impl_->joint_sub.shutdown();
}

core::Observation RosRobot::observe() {
  Impl& i = *impl_;
  const ::ros::Time min_stamp =
      i.last_action_end.isZero() ? ::ros::Time(0) : i.last_action_end + ::ros::Duration(options_.settle_time);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.observe_timeout);
  sensor_msgs::PointCloud2ConstPtr cloud;
  sensor_msgs::ImageConstPtr image;
  sensor_msgs::JointStateConstPtr joints;
  {
    std::unique_lock<std::mutex> lock(i.mutex);
    const auto cloud_fresh = [&] { return i.cloud && i.cloud->header.stamp >= min_stamp; };
    const auto image_fresh = [&] {
      return options_.image_topic.empty() || (i.image && i.image->header.stamp >= min_stamp);
    };
    // The gripper's opening comes with the joint states: the first cloud can
    // come before the first of them.
    const auto joints_known = [&] { return options_.joint_states_topic.empty() || i.joints != nullptr; };
    if (!i.fresh.wait_until(lock, deadline, [&] { return cloud_fresh() && image_fresh() && joints_known(); })) {
      const std::string after =
          i.last_action_end.isZero() ? "" : " stamped " + seconds(options_.settle_time) + " after the last action";
      if (!cloud_fresh()) {
        throw Error(std::string(i.cloud ? "no new point cloud" : "no point cloud") + " on " +
                    options_.cloud_topic + after + " within " + seconds(options_.observe_timeout) + " (" +
                    std::to_string(i.cloud_sub.getNumPublishers()) +
                    " publishers): is the camera driver running? (rostopic hz " + options_.cloud_topic + ")");
      }
      if (image_fresh()) {
        throw Error("no joint state naming " + options_.gripper_joint + " on " + options_.joint_states_topic +
                    " within " + seconds(options_.observe_timeout) +
                    "; set joint_states_topic to \"\" if the robot publishes none");
      }
      throw Error(std::string("no image on ") + options_.image_topic + after + " within " +
                  seconds(options_.observe_timeout) + " (" + std::to_string(i.image_sub.getNumPublishers()) +
                  " publishers); set image_topic to \"\" if the robot has none");
    }
    // With a truth topic, the latest cloud counts once its truth has come too
    // (a newer cloud replaces it meanwhile: the match is by stamp). Its own
    // timeout: the simulator's first truth of a scene takes long to compute.
    if (!options_.truth_topic.empty()) {
      const auto truth_found = [&] {
        i.truth = nullptr;
        for (const auto& t : i.truths) {
          if (t->header.stamp == i.cloud->header.stamp) i.truth = t;
        }
        return i.truth != nullptr;
      };
      const auto truth_deadline =
          std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.truth_timeout);
      if (!i.fresh.wait_until(lock, truth_deadline, truth_found)) {
        throw Error("no ground truth on " + options_.truth_topic + " for the latest cloud within " +
                    seconds(options_.truth_timeout) +
                    " (truth_timeout); set truth_topic to \"\" when the robot publishes none");
      }
    }
    cloud = i.cloud;
    image = i.image;
    joints = i.joints;
    ++i.stats.clouds_observed;
  }
  core::Observation observation;
  try {
    observation.cloud = cloud_from_message(*cloud);
  } catch (const Error& e) {
    throw Error("cloud on " + options_.cloud_topic + " rejected: " + e.what());
  }
  const std::string& frame = observation.cloud.frame_id;
  if (frame.empty()) throw Error("cloud on " + options_.cloud_topic + " rejected: header.frame_id is empty");
  if (!options_.camera_frame.empty() && frame != options_.camera_frame) {
    throw Error("cloud on " + options_.cloud_topic + " is in frame \"" + frame + "\", camera_frame is \"" +
                options_.camera_frame + "\"");
  }
  if (image) {
    try {
      observation.rgb = image_from_message(*image);
    } catch (const Error& e) {
      throw Error("image on " + options_.image_topic + " rejected: " + e.what());
    }
  }
  if (joints) observation.gripper_opening = joint_position(*joints, options_.gripper_joint);
  observation.stamp = cloud->header.stamp.toSec();
  try {
    const geometry_msgs::TransformStamped t = i.tf_buffer.lookupTransform(
        options_.base_frame, frame, cloud->header.stamp, ::ros::Duration(options_.tf_timeout));
    i.base_from_camera = to_eigen(t.transform);
  } catch (const tf2::TransformException& e) {
    throw Error("no tf transform from the camera frame \"" + frame + "\" to the base frame \"" +
                options_.base_frame + "\" at the cloud's stamp within " + seconds(options_.tf_timeout) +
                ": " + e.what());
  }
  i.have_observation = true;
  i.observed_pub.publish(cloud->header);
  return observation;
}

std::optional<Robot::View> RosRobot::next_view(std::uint64_t after, double timeout_seconds) {
  Impl& i = *impl_;
  sensor_msgs::PointCloud2ConstPtr cloud;
  sensor_msgs::JointStateConstPtr joints;
  View view;
  {
    std::unique_lock<std::mutex> lock(i.mutex);
    const auto newer = [&] { return i.cloud && i.stats.clouds_received > after; };
    if (!i.fresh.wait_for(lock, std::chrono::duration<double>(std::max(0.0, timeout_seconds)), newer)) {
      return std::nullopt;
    }
    cloud = i.cloud;
    joints = i.joints;
    view.sequence = i.stats.clouds_received;
  }
  try {
    view.observation.cloud = cloud_from_message(*cloud);
  } catch (const Error& e) {
    throw Error("cloud on " + options_.cloud_topic + " rejected: " + e.what());
  }
  view.observation.cloud.labels.clear();
  if (joints) view.observation.gripper_opening = joint_position(*joints, options_.gripper_joint);
  view.observation.stamp = cloud->header.stamp.toSec();
  return view;
}

core::Outcome RosRobot::execute(const core::Action& action) {
  Impl& i = *impl_;
  if (!i.have_observation) throw Error("ros: execute() before any observe(): the target's frame is unknown");
  if (!action.target.allFinite() || !action.normal.allFinite()) {
    throw Error("ros: the action's target and normal must be finite");
  }
  if (!i.client.isServerConnected() && !i.client.waitForServer(::ros::Duration(options_.server_timeout))) {
    throw Error("no affmap_msgs/Primitive action server on " + options_.action + " within " +
                seconds(options_.server_timeout) +
                ": start the robot's primitive server (sim_pr2_node for the simulator)");
  }
  const Eigen::Vector3f target = i.base_from_camera * action.target;
  const Eigen::Vector3f normal = (i.base_from_camera.linear() * action.normal).normalized();
  affmap_msgs::PrimitiveGoal goal;
  goal.primitive = std::string(core::to_string(action.primitive));
  goal.target.header.frame_id = options_.base_frame;
  goal.target.header.stamp = ::ros::Time::now();
  goal.target.point.x = target.x();
  goal.target.point.y = target.y();
  goal.target.point.z = target.z();
  goal.normal.header = goal.target.header;
  goal.normal.vector.x = normal.x();
  goal.normal.vector.y = normal.y();
  goal.normal.vector.z = normal.z();
  goal.max_tilt = options_.max_tilt;
  goal.roll_tolerance = options_.roll_tolerance;
  goal.approach_distance = options_.approach_distance;
  goal.push_distance = options_.push_distance;
  goal.arm = std::string(core::to_string(action.arm));

  const ::ros::WallTime start = ::ros::WallTime::now();
  i.goal_active = true;
  i.client.sendGoal(goal);
  const bool finished = i.client.waitForResult(::ros::Duration(options_.action_timeout));
  core::Outcome outcome;
  if (!finished) {
    i.client.cancelGoal();
    outcome.status = core::OutcomeStatus::failed;
    outcome.reason = "no result from " + options_.action + " within " + seconds(options_.action_timeout) +
                     " (goal cancelled)";
  } else {
    const actionlib::SimpleClientGoalState state = i.client.getState();
    const affmap_msgs::PrimitiveResultConstPtr result = i.client.getResult();
    if (state == actionlib::SimpleClientGoalState::SUCCEEDED && result) {
      switch (result->status) {
        case affmap_msgs::PrimitiveResult::EXECUTED: outcome.status = core::OutcomeStatus::executed; break;
        case affmap_msgs::PrimitiveResult::UNREACHABLE: outcome.status = core::OutcomeStatus::unreachable; break;
        default: outcome.status = core::OutcomeStatus::failed; break;
      }
      outcome.reason = result->reason;
      if (result->status > affmap_msgs::PrimitiveResult::FAILED) {
        outcome.reason = "unknown result status " + std::to_string(result->status);
      }
      try {
        outcome.arm = core::parse_arm(result->arm.empty() ? "automatic" : result->arm);
      } catch (const Error&) {
        outcome.status = core::OutcomeStatus::failed;
        outcome.reason = "the action server named an unknown arm \"" + result->arm + "\"";
      }
      if (std::isfinite(result->gripper_opening)) outcome.gripper_opening = result->gripper_opening;
      if (std::isfinite(result->shortfall) && result->shortfall >= 0.0) outcome.shortfall = result->shortfall;
      outcome.duration = result->duration;
    } else {
      outcome.status = core::OutcomeStatus::failed;
      outcome.reason = "goal " + state.toString() + (state.getText().empty() ? "" : ": " + state.getText());
      if (result && !result->reason.empty()) outcome.reason += " (" + result->reason + ")";
    }
  }
  // Late status messages of this goal must not reach the next one's handle.
  i.client.stopTrackingGoal();
  i.goal_active = false;
  if (outcome.duration <= 0.0) outcome.duration = (::ros::WallTime::now() - start).toSec();
  i.last_action_end = ::ros::Time::now();
  return outcome;
}

std::vector<std::uint8_t> RosRobot::ground_truth(const std::string& affordance) const {
  if (options_.truth_topic.empty()) throw Error("ros: no truth_topic, so no ground truth");
  if (!impl_->truth) throw Error("ros: ground truth asked before any observation");
  return truth_from_message(*impl_->truth, affordance);
}

bool RosRobot::wait(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) {
    throw Error("ros: a wait must be a finite, non-negative number of seconds, got " + std::to_string(seconds));
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  return true;
}

void RosRobot::cancel() {
  if (impl_ && impl_->goal_active) impl_->client.cancelAllGoals();
}

std::string observed_topic(const RosOptions& options) {
  const std::string& p = options.map_topic_prefix;
  return (!p.empty() && p.back() == '/' ? p.substr(0, p.size() - 1) : p) + "/observed";
}

RosRobot::Stats RosRobot::stats() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

}  // namespace affmap::robot::ros
