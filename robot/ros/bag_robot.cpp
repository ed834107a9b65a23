#include "robot/ros/bag_robot.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include <Eigen/Geometry>
#include <affmap_msgs/PrimitiveAction.h>
#include <nlohmann/json.hpp>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include "engine/core/error.h"
#include "robot/ros/message_conversion.h"
#include "robot/ros/ros_robot.h"

namespace affmap::robot::ros {
namespace {

struct Interaction {
  ::ros::Time sent;  // bag time of the goal
  affmap_msgs::PrimitiveGoal goal;
  std::string id;
  ::ros::Time answered;  // bag time of the result; zero when none was recorded
  affmap_msgs::PrimitiveResult result;
};

struct Stamped {
  ::ros::Time stamp;     // header stamp
  ::ros::Time received;  // bag time
};

}  // namespace

struct BagRobot::Impl {
  RosOptions options;
  double tolerance = 0.01;
  rosbag::Bag bag;
  std::vector<Stamped> clouds;             // in bag order
  std::vector<::ros::Time> observed;       // stamps of the clouds the run took
  std::vector<Interaction> interactions;   // in the order the goals were sent
  tf2::BufferCore tf{::ros::Duration(1e6)};
  std::size_t observations = 0, actions = 0;
  Eigen::Isometry3f base_from_camera = Eigen::Isometry3f::Identity();
  bool have_observation = false;

  template <class M>
  boost::shared_ptr<M> read_one(const std::string& topic, ::ros::Time received) const {
    rosbag::View view(bag, rosbag::TopicQuery(topic), received, received);
    for (const rosbag::MessageInstance& m : view) {
      if (auto message = m.instantiate<M>()) return message;
    }
    return nullptr;
  }

  /// Index in `clouds` of the next observation.
  std::size_t next_cloud() const {
    if (observations < observed.size()) {
      for (std::size_t k = 0; k < clouds.size(); ++k) {
        if (clouds[k].stamp == observed[observations]) return k;
      }
      throw Error("the bag names observed cloud " + std::to_string(observations + 1) + " (stamp " +
                  std::to_string(observed[observations].toSec()) + ") but does not hold it on " +
                  options.cloud_topic);
    }
    if (actions == 0 || actions > interactions.size()) {
      // Before the first action (or past the goals): the last cloud before the next goal.
      const ::ros::Time limit = actions < interactions.size() ? interactions[actions].sent : ::ros::TIME_MAX;
      std::size_t best = clouds.size();
      for (std::size_t k = 0; k < clouds.size(); ++k) {
        if (clouds[k].received < limit) best = k;
      }
      if (best < clouds.size()) return best;
    } else {
      const Interaction& last = interactions[actions - 1];
      const ::ros::Time after = (last.answered.isZero() ? last.sent : last.answered) +
                                ::ros::Duration(options.settle_time);
      for (std::size_t k = 0; k < clouds.size(); ++k) {
        if (clouds[k].stamp >= after) return k;
      }
    }
    throw Error("the recording has no cloud on " + options.cloud_topic + " for observation " +
                std::to_string(observations + 1) + " (after " + std::to_string(actions) + " actions)");
  }
};

BagRobot::BagRobot(const std::string& path, const RosOptions& options, double target_tolerance)
    : impl_(std::make_unique<Impl>()) {
  Impl& i = *impl_;
  options.validate();
  i.options = options;
  i.tolerance = target_tolerance;
  try {
    i.bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw Error("cannot read the bag " + path + ": " + e.what());
  }
  const std::string goal_topic = options.action + "/goal";
  const std::string result_topic = options.action + "/result";
  const std::string observed = observed_topic(options);
  std::map<std::string, affmap_msgs::PrimitiveActionResultConstPtr> results;
  std::map<std::string, ::ros::Time> answered;
  rosbag::View view(i.bag, rosbag::TopicQuery({options.cloud_topic, goal_topic, result_topic, observed, "/tf",
                                               "/tf_static"}));
  for (const rosbag::MessageInstance& m : view) {
    const std::string& topic = m.getTopic();
    if (topic == options.cloud_topic) {
      // Only the header is needed now; the cloud is read again when observed.
      const auto cloud = m.instantiate<sensor_msgs::PointCloud2>();
      if (cloud) i.clouds.push_back({cloud->header.stamp, m.getTime()});
    } else if (topic == goal_topic) {
      if (const auto g = m.instantiate<affmap_msgs::PrimitiveActionGoal>()) {
        i.interactions.push_back({m.getTime(), g->goal, g->goal_id.id, ::ros::Time(), {}});
      }
    } else if (topic == result_topic) {
      if (const auto r = m.instantiate<affmap_msgs::PrimitiveActionResult>()) {
        results[r->status.goal_id.id] = r;
        answered[r->status.goal_id.id] = m.getTime();
      }
    } else if (topic == observed) {
      if (const auto h = m.instantiate<std_msgs::Header>()) i.observed.push_back(h->stamp);
    } else if (const auto t = m.instantiate<tf2_msgs::TFMessage>()) {
      for (const geometry_msgs::TransformStamped& transform : t->transforms) {
        i.tf.setTransform(transform, "bag", topic == "/tf_static");
      }
    }
  }
  for (Interaction& interaction : i.interactions) {
    const auto r = results.find(interaction.id);
    if (r == results.end()) continue;
    interaction.result = r->second->result;
    interaction.answered = answered[interaction.id];
  }
  if (i.clouds.empty()) throw Error("the bag " + path + " holds no cloud on " + options.cloud_topic);
}

BagRobot::~BagRobot() = default;

std::size_t BagRobot::cloud_count() const { return impl_->clouds.size(); }
std::size_t BagRobot::goal_count() const { return impl_->interactions.size(); }

core::Observation BagRobot::observe() {
  Impl& i = *impl_;
  const Stamped& at = i.clouds[i.next_cloud()];
  const auto message = i.read_one<sensor_msgs::PointCloud2>(i.options.cloud_topic, at.received);
  if (!message) throw Error("the bag's cloud at " + std::to_string(at.received.toSec()) + " cannot be read");
  core::Observation observation;
  observation.cloud = cloud_from_message(*message);
  observation.stamp = message->header.stamp.toSec();
  if (!i.options.image_topic.empty()) {
    // The image stamped nearest the cloud, within one second.
    rosbag::View images(i.bag, rosbag::TopicQuery(i.options.image_topic), at.received - ::ros::Duration(1.0),
                        at.received + ::ros::Duration(1.0));
    double best = 1e9;
    for (const rosbag::MessageInstance& m : images) {
      const auto image = m.instantiate<sensor_msgs::Image>();
      if (!image) continue;
      const double gap = std::abs((image->header.stamp - message->header.stamp).toSec());
      if (gap < best) {
        best = gap;
        observation.rgb = image_from_message(*image);
      }
    }
  }
  if (!i.options.joint_states_topic.empty()) {
    rosbag::View joints(i.bag, rosbag::TopicQuery(i.options.joint_states_topic), ::ros::TIME_MIN, at.received);
    for (const rosbag::MessageInstance& m : joints) {
      if (const auto state = m.instantiate<sensor_msgs::JointState>()) {
        if (const auto position = joint_position(*state, i.options.gripper_joint)) {
          observation.gripper_opening = position;
        }
      }
    }
  }
  try {
    const geometry_msgs::TransformStamped t =
        i.tf.lookupTransform(i.options.base_frame, observation.cloud.frame_id, message->header.stamp);
    const auto& q = t.transform.rotation;
    const auto& p = t.transform.translation;
    i.base_from_camera.linear() = Eigen::Quaternionf(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
    i.base_from_camera.translation() = Eigen::Vector3f(p.x, p.y, p.z);
  } catch (const tf2::TransformException& e) {
    throw Error("the bag's tf has no transform from \"" + observation.cloud.frame_id + "\" to \"" +
                i.options.base_frame + "\": " + e.what());
  }
  i.have_observation = true;
  ++i.observations;
  return observation;
}

core::Outcome BagRobot::execute(const core::Action& action) {
  Impl& i = *impl_;
  if (!i.have_observation) throw Error("bag: execute() before any observe()");
  if (i.actions >= i.interactions.size()) {
    throw Error("the recording holds " + std::to_string(i.interactions.size()) + " actions; action " +
                std::to_string(i.actions + 1) + " was never sent on the robot");
  }
  const Interaction& recorded = i.interactions[i.actions++];
  core::Outcome outcome;
  const Eigen::Vector3f target = i.base_from_camera * action.target;
  const Eigen::Vector3f was(recorded.goal.target.point.x, recorded.goal.target.point.y,
                            recorded.goal.target.point.z);
  const float gap = (target - was).norm();
  if (recorded.goal.primitive != core::to_string(action.primitive) || gap > i.tolerance) {
    outcome.status = core::OutcomeStatus::failed;
    char text[200];
    std::snprintf(text, sizeof text, "recorded action %zu was a %s %.3f m from this %s target",
                  i.actions, recorded.goal.primitive.c_str(), gap, std::string(core::to_string(action.primitive)).c_str());
    outcome.reason = std::string(text) + " (replay with the recorded session's config and seed)";
    return outcome;
  }
  if (recorded.answered.isZero()) {
    outcome.status = core::OutcomeStatus::failed;
    outcome.reason = "the recording has no result for action " + std::to_string(i.actions);
    return outcome;
  }
  const affmap_msgs::PrimitiveResult& r = recorded.result;
  outcome.status = r.status == affmap_msgs::PrimitiveResult::EXECUTED      ? core::OutcomeStatus::executed
                   : r.status == affmap_msgs::PrimitiveResult::UNREACHABLE ? core::OutcomeStatus::unreachable
                                                                           : core::OutcomeStatus::failed;
  outcome.reason = r.reason;
  try {
    outcome.arm = core::parse_arm(r.arm.empty() ? "automatic" : r.arm);
  } catch (const Error&) {
    outcome.arm = core::Arm::automatic;
  }
  if (std::isfinite(r.gripper_opening)) outcome.gripper_opening = r.gripper_opening;
  if (std::isfinite(r.shortfall) && r.shortfall >= 0.0) outcome.shortfall = r.shortfall;
  outcome.duration = r.duration;
  return outcome;
}

nlohmann::json BagRobot::state() const {
  return {{"observations", impl_->observations}, {"actions", impl_->actions}};
}

void BagRobot::restore_state(const nlohmann::json& state) {
  if (!state.is_object() || !state.contains("observations") || !state.contains("actions") ||
      !state["observations"].is_number_unsigned() || !state["actions"].is_number_unsigned()) {
    throw Error("bag robot state must be {\"observations\": n, \"actions\": n}");
  }
  const std::size_t actions = state["actions"];
  if (actions > impl_->interactions.size()) {
    throw Error("bag robot state: action " + std::to_string(actions) + " is beyond the recording's " +
                std::to_string(impl_->interactions.size()));
  }
  impl_->observations = state["observations"];
  impl_->actions = actions;
}

}  // namespace affmap::robot::ros
