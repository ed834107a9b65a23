// RosRobot and RosMapPublisher against a real ROS master (started by the
// test process), test publishers and sim_pr2_node.

#include "robot/ros/ros_robot.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>
#include <vector>

#include <actionlib/client/simple_action_client.h>
#include <affmap_msgs/PrimitiveAction.h>
#include <gtest/gtest.h>
#include <geometry_msgs/PointStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include "engine/core/error.h"
#include "robot/ros/message_conversion.h"
#include "robot/ros/ros_map_publisher.h"
#include "robot/ros/ros_node.h"
#include "robot/sim/sim_robot.h"
#include "tests/robot/ros/ros_test_env.h"

namespace affmap::robot::ros {
namespace {

auto* const environment =
    static_cast<testing::RosMasterEnvironment*>(::testing::AddGlobalTestEnvironment(new testing::RosMasterEnvironment));

RosOptions quiet_options(const std::string& cloud_topic) {
  RosOptions o;
  o.cloud_topic = cloud_topic;
  o.image_topic = "";
  o.joint_states_topic = "";
  o.observe_timeout = 10.0;  // generous: the machine may be loaded; silence is tested apart
  o.tf_timeout = 0.3;
  return o;
}

core::Cloud small_cloud(std::uint32_t n, const std::string& frame) {
  core::Cloud cloud;
  cloud.width = n;
  cloud.frame_id = frame;
  for (std::uint32_t i = 0; i < n; ++i) {
    core::Point p;
    p.x = 0.001f * i;
    p.y = 0.0f;
    p.z = 1.0f;
    cloud.points.push_back(p);
  }
  return cloud;
}

std::string observe_error(RosRobot& robot) {
  try {
    robot.observe();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::size_t resident_bytes() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") {
      std::size_t kb = 0;
      status >> kb;
      return kb * 1024;
    }
  }
  return 0;
}

TEST(RosRobot, ASilentCloudTopicIsAClearError) {
  RosOptions options = quiet_options("/silent/points");
  options.observe_timeout = 1.0;
  RosRobot robot(options);
  EXPECT_EQ(observe_error(robot),
            "no point cloud on /silent/points within 1.00 s (0 publishers): is the camera driver running? "
            "(rostopic hz /silent/points)");
}

TEST(RosRobot, BadCloudsAreRejectedNamingTheField) {
  start_node("affmap_test", 5.0);
  ::ros::NodeHandle nh;
  ::ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>("/bad/points", 1, true);
  sensor_msgs::PointCloud2 m = cloud_to_message(small_cloud(10, "camera"));
  m.fields[2].name = "depth";
  m.header.stamp = ::ros::Time::now();
  pub.publish(m);
  RosRobot robot(quiet_options("/bad/points"));
  EXPECT_EQ(observe_error(robot),
            "cloud on /bad/points rejected: point cloud has no field z (fields: x, y, depth, rgb)");

  core::Cloud nan = small_cloud(10, "camera");
  for (core::Point& p : nan.points) p.z = NAN;
  m = cloud_to_message(nan);
  m.header.stamp = ::ros::Time::now();
  pub.publish(m);
  for (int i = 0; i < 100 && robot.stats().clouds_received < 2; ++i) ::ros::WallDuration(0.02).sleep();
  EXPECT_EQ(observe_error(robot),
            "cloud on /bad/points rejected: point cloud has no point with finite x, y, z (all NaN)");
}

TEST(RosRobot, AMissingTransformIsAClearError) {
  start_node("affmap_test", 5.0);
  ::ros::NodeHandle nh;
  ::ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>("/untransformed/points", 1, true);
  sensor_msgs::PointCloud2 m = cloud_to_message(small_cloud(10, "nowhere_frame"));
  m.header.stamp = ::ros::Time::now();
  pub.publish(m);
  RosRobot robot(quiet_options("/untransformed/points"));
  const std::string e = observe_error(robot);
  EXPECT_EQ(e.rfind("no tf transform from the camera frame \"nowhere_frame\" to the base frame \"base_link\" at "
                    "the cloud's stamp within 0.30 s: ",
                    0),
            0u)
      << e;
}

TEST(RosRobot, KeepsOnlyTheLatestCloudUnder30HzOfFullClouds) {
  start_node("affmap_test", 5.0);
  ::ros::NodeHandle nh;
  ::ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>("/flood/points", 1);
  RosOptions options = quiet_options("/flood/points");
  options.base_frame = "camera";  // tf's identity: a frame to itself
  RosRobot robot(options);
  for (int i = 0; i < 200 && pub.getNumSubscribers() == 0; ++i) ::ros::WallDuration(0.01).sleep();
  ASSERT_EQ(pub.getNumSubscribers(), 1u);

  // 512 × 424 = 217 088 points (3.5 MB a message); point 0's x carries the index.
  core::Cloud cloud = small_cloud(512 * 424, "camera");
  cloud.width = 512;
  cloud.height = 424;
  sensor_msgs::PointCloud2 message = cloud_to_message(cloud);
  std::atomic<int> published{0};
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    ::ros::WallRate rate(30.0);
    for (int index = 1; !stop && index <= 150; ++index) {
      const float x = static_cast<float>(index);
      std::memcpy(message.data.data(), &x, 4);
      message.header.stamp = ::ros::Time::now();
      pub.publish(message);
      published = index;
      rate.sleep();
    }
  });
  // A slow run: observes, then "segments" for a third of a second.
  robot.observe();
  const std::size_t rss_start = resident_bytes();
  int previous = 0;
  for (int k = 0; k < 6; ++k) {
    const core::Observation o = robot.observe();
    const int index = static_cast<int>(o.cloud.points[0].x);
    EXPECT_GE(index, previous);
    previous = index;
    ::ros::WallDuration(0.33).sleep();
  }
  const std::size_t rss_end = resident_bytes();
  stop = true;
  publisher.join();
  // Once the publisher is quiet, the cloud held is the last one published.
  const RosRobot::Stats before = robot.stats();
  for (int i = 0; i < 100; ++i) {
    ::ros::WallDuration(0.05).sleep();
    const core::Observation o = robot.observe();
    if (static_cast<int>(o.cloud.points[0].x) == published) break;
  }
  EXPECT_EQ(static_cast<int>(robot.observe().cloud.points[0].x), published.load());
  EXPECT_GT(before.clouds_received, 20u);
  EXPECT_EQ(before.clouds_observed, 7u);  // one conversion per observe(), none for the skipped clouds
  // A queue of the clouds not observed would hold > 150 MB; latest-only holds one.
  EXPECT_LT(rss_end, rss_start + 40u * 1024 * 1024) << "start " << rss_start << ", end " << rss_end;
}

/// The default robot options, with time for sim_pr2_node's first frames.
RosOptions sim_node_options() {
  RosOptions options = load_ros_options(default_ros_config_path());
  options.observe_timeout = 20.0;
  return options;
}

/// A push target on the table that the simulator's arms reach, in the camera frame.
core::Action reachable_push() {
  auto sim = robot::sim::make_sim_robot("kitchen", {});
  const core::Observation o = sim->observe();
  const Eigen::Vector3f up = sim->world_from_camera().linear().transpose() * Eigen::Vector3f::UnitZ();
  for (std::size_t i = o.cloud.size() / 2; i < o.cloud.size(); i += 997) {
    const core::Point& p = o.cloud.points[i];
    if (!p.valid()) continue;
    core::Action action;
    action.target = Eigen::Vector3f(p.x, p.y, p.z);
    action.normal = up;
    auto probe = robot::sim::make_sim_robot("kitchen", {});
    if (probe->execute(action).status == core::OutcomeStatus::executed) return action;
  }
  ADD_FAILURE() << "no reachable push target in the kitchen scene";
  return {};
}

std::unique_ptr<testing::Child> start_sim_node(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv = {AFFMAP_SIM_PR2_NODE, "--cloud-rate", "10"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  const std::string log = std::string(std::getenv("ROS_LOG_DIR")) + "/sim_pr2_node.log";
  return std::make_unique<testing::Child>(argv, log);
}

TEST(RosRobot, ObservesAndActsThroughSimPr2Node) {
  const core::Action action = reachable_push();
  auto node = start_sim_node();
  RosOptions options = sim_node_options();
  RosRobot robot(options);
  const core::Observation before = robot.observe();
  EXPECT_EQ(before.cloud.width, 512u);
  EXPECT_EQ(before.cloud.height, 424u);
  EXPECT_EQ(before.cloud.frame_id, "kinect2_rgb_optical_frame");
  ASSERT_TRUE(before.rgb.has_value());
  EXPECT_EQ(before.rgb->width, 512);
  ASSERT_TRUE(before.gripper_opening.has_value());
  EXPECT_DOUBLE_EQ(*before.gripper_opening, 0.0);

  const core::Outcome outcome = robot.execute(action);
  EXPECT_EQ(outcome.status, core::OutcomeStatus::executed) << outcome.reason;
  EXPECT_NE(outcome.arm, core::Arm::automatic);
  EXPECT_GT(outcome.duration, 0.0);
  const core::Observation after = robot.observe();
  EXPECT_GE(after.stamp, before.stamp + options.settle_time);
  EXPECT_TRUE(node->running());
}

TEST(RosRobot, AnActionServerDyingMidGoalGivesAFailedOutcomeAfterTheTimeout) {
  const core::Action action = reachable_push();
  auto node = start_sim_node({"--pacing", "10"});  // a push lasts tens of seconds
  RosOptions options = sim_node_options();
  options.action_timeout = 2.0;
  RosRobot robot(options);
  robot.observe();
  std::thread killer([&] {
    ::ros::WallDuration(0.7).sleep();
    node->kill();
  });
  const core::Outcome outcome = robot.execute(action);
  killer.join();
  EXPECT_EQ(outcome.status, core::OutcomeStatus::failed);
  EXPECT_EQ(outcome.reason, "no result from /affmap/primitive within 2.00 s (goal cancelled)");
}

TEST(RosRobot, KeepsObservingAndActingWhenTheMasterRestarts) {
  // Connections between nodes are peer to peer: the master is needed to
  // find each other, not to talk.
  const core::Action action = reachable_push();
  auto node = start_sim_node();
  RosOptions options = sim_node_options();
  RosRobot robot(options);
  const core::Observation first = robot.observe();
  environment->kill_master();
  const core::Outcome outcome = robot.execute(action);
  EXPECT_EQ(outcome.status, core::OutcomeStatus::executed) << outcome.reason;
  const core::Observation second = robot.observe();
  EXPECT_GT(second.stamp, first.stamp);
  environment->start_master();
  const std::uint64_t received = robot.stats().clouds_received;
  for (int i = 0; i < 500 && robot.stats().clouds_received == received; ++i) ::ros::WallDuration(0.02).sleep();
  const core::Observation third = robot.observe();
  EXPECT_GT(third.stamp, second.stamp);
  EXPECT_EQ(robot.execute(action).status, core::OutcomeStatus::executed);
}

TEST(RosRobot, CancelEndsTheGoalInFlightAsFailed) {
  const core::Action action = reachable_push();
  auto node = start_sim_node({"--pacing", "0.5"});  // the push takes a few seconds
  RosOptions options = sim_node_options();
  RosRobot robot(options);
  robot.observe();
  std::thread canceller([&] {
    ::ros::WallDuration(0.5).sleep();
    robot.cancel();
  });
  const core::Outcome outcome = robot.execute(action);
  canceller.join();
  EXPECT_EQ(outcome.status, core::OutcomeStatus::failed);
  EXPECT_EQ(outcome.reason.rfind("goal PREEMPTED", 0), 0u) << outcome.reason;
  // The robot goes on: the next observation shows the scene after the motion.
  EXPECT_NO_THROW(robot.observe());
}

/// The node's action server holds the simulator through the motion; its
/// camera streams the motion meanwhile (for a live map), and every cloud of
/// it is stamped before the action ends: none is taken for the observation
/// after the action. `config`: both sides' ROS options file.
void expect_a_paced_motion_streamed(const std::string& config) {
  const core::Action action = reachable_push();
  auto node = start_sim_node({"--pacing", "0.5", "--config", config});  // the push takes a few seconds
  RosOptions options = load_ros_options(config);
  options.observe_timeout = 20.0;
  RosRobot robot(options);
  robot.observe();
  std::atomic<bool> done{false};
  std::vector<double> stamps;  // of the clouds received while the primitive runs
  std::thread watcher([&] {
    std::uint64_t seen = 0;
    while (!done) {
      if (auto view = robot.next_view(seen, 0.1)) {
        seen = view->sequence;
        stamps.push_back(view->observation.stamp);
      }
    }
  });
  const double start = ::ros::Time::now().toSec();
  const core::Outcome outcome = robot.execute(action);
  const double end = ::ros::Time::now().toSec();
  done = true;
  watcher.join();
  ASSERT_EQ(outcome.status, core::OutcomeStatus::executed) << outcome.reason;
  ASSERT_GT(end - start, 1.0);
  const auto inside = std::count_if(stamps.begin(), stamps.end(),
                                    [&](double t) { return t > start + 0.2 && t < end - 0.2; });
  EXPECT_GE(inside, 3) << "of " << stamps.size() << " clouds during a motion of " << end - start << " s";
  const core::Observation after = robot.observe();
  EXPECT_GE(after.stamp, end);
}

TEST(RosRobot, APacedSimNodeStreamsItsCameraWhileThePrimitiveRuns) {
  expect_a_paced_motion_streamed(default_ros_config_path());
}

TEST(RosRobot, APacedSimNodeStreamsItsCameraWhileThePrimitiveRunsAlsoWithItsTruthTopic) {
  // With configs/ros/sim_pr2.json the node also publishes each observed
  // cloud's truth, under the simulator's lock too.
  const std::string config =
      (std::filesystem::path(default_ros_config_path()).parent_path() / "sim_pr2.json").string();
  ASSERT_FALSE(load_ros_options(config).truth_topic.empty()) << config;
  expect_a_paced_motion_streamed(config);
}

TEST(RosRobot, AGoalTheSimulatorRefusesIsAbortedWithItsReasonAndTheNodeGoesOn) {
  // RosRobot never sends a target that is not finite; another client may.
  auto node = start_sim_node({"--pacing", "0.5"});
  RosOptions options = sim_node_options();
  RosRobot robot(options);
  robot.observe();
  actionlib::SimpleActionClient<affmap_msgs::PrimitiveAction> client(options.action, true);
  ASSERT_TRUE(client.waitForServer(::ros::Duration(10.0)));
  affmap_msgs::PrimitiveGoal goal;
  goal.primitive = "push";
  goal.arm = "automatic";
  goal.target.header.frame_id = goal.normal.header.frame_id = options.base_frame;
  goal.target.point.x = std::numeric_limits<double>::quiet_NaN();
  goal.normal.vector.z = 1.0;
  ASSERT_EQ(client.sendGoalAndWait(goal, ::ros::Duration(20.0)).state_, actionlib::SimpleClientGoalState::ABORTED);
  EXPECT_NE(client.getState().getText().find("finite"), std::string::npos) << client.getState().getText();
  EXPECT_EQ(robot.execute(reachable_push()).status, core::OutcomeStatus::executed);
  EXPECT_NO_THROW(robot.observe());
}

/// A latched 10-point cloud in the frame "camera", stamped now, on `topic`.
struct LatchedCloud {
  ::ros::Publisher publisher;
  sensor_msgs::PointCloud2 message;
};
LatchedCloud publish_latched_cloud(::ros::NodeHandle& nh, const std::string& topic) {
  LatchedCloud c{nh.advertise<sensor_msgs::PointCloud2>(topic, 1, true), cloud_to_message(small_cloud(10, "camera"))};
  c.message.header.stamp = ::ros::Time::now();
  c.publisher.publish(c.message);
  return c;
}

/// quiet_options() for clouds in the frame "camera", taken as the base frame.
RosOptions camera_options(const std::string& cloud_topic) {
  RosOptions o = quiet_options(cloud_topic);
  o.base_frame = "camera";
  return o;
}

TEST(RosRobot, ExecuteWithoutAnActionServerIsAClearError) {
  start_node("affmap_test", 5.0);
  ::ros::NodeHandle nh;
  const LatchedCloud cloud = publish_latched_cloud(nh, "/alone/points");
  RosOptions options = camera_options("/alone/points");
  options.action = "/nobody/primitive";
  options.server_timeout = 0.5;
  RosRobot robot(options);
  robot.observe();
  try {
    robot.execute(core::Action{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "no affmap_msgs/Primitive action server on /nobody/primitive within 0.50 s: start the robot's "
                 "primitive server (sim_pr2_node for the simulator)");
  }
}

TEST(RosRobot, ACloudWaitsForItsTruthUpToTheTruthTimeout) {
  start_node("affmap_test", 5.0);
  ::ros::NodeHandle nh;
  const LatchedCloud cloud = publish_latched_cloud(nh, "/untrue/points");
  ::ros::Publisher truths = nh.advertise<sensor_msgs::PointCloud2>("/untrue/truth", 1, true);
  RosOptions options = camera_options("/untrue/points");
  options.truth_topic = "/untrue/truth";
  options.truth_timeout = 0.5;
  RosRobot robot(options);
  // The cloud comes; its truth does not: the error names the truth's topic
  // and timeout, not the camera's.
  EXPECT_EQ(observe_error(robot),
            "no ground truth on /untrue/truth for the latest cloud within 0.50 s (truth_timeout); set truth_topic "
            "to \"\" when the robot publishes none");
  // Its stamp's truth, once it has come, is taken with it (latched: a
  // robot that subscribes later gets both).
  TruthFields fields{{"push", std::vector<std::uint8_t>(10, 1)}};
  sensor_msgs::PointCloud2 truth = truth_to_message(10, 1, fields);
  truth.header.stamp = cloud.message.header.stamp;
  truth.header.frame_id = "camera";
  truths.publish(truth);
  RosOptions patient = options;
  patient.truth_timeout = 30.0;
  RosRobot late(patient);
  EXPECT_EQ(observe_error(late), "");
  EXPECT_EQ(late.ground_truth("push"), std::vector<std::uint8_t>(10, 1));
}

TEST(RosMapPublisher, MapsAndTargetReachASubscriber) {
  RosMapPublisher maps("/affmap_test");
  ::ros::NodeHandle nh;
  ::ros::CallbackQueue queue;
  nh.setCallbackQueue(&queue);
  sensor_msgs::PointCloud2ConstPtr received;
  geometry_msgs::PointStampedConstPtr target;
  ::ros::Subscriber a = nh.subscribe<sensor_msgs::PointCloud2>(
      "/affmap_test/relevance", 1, [&](const sensor_msgs::PointCloud2ConstPtr& m) { received = m; });
  ::ros::Subscriber b = nh.subscribe<geometry_msgs::PointStamped>(
      "/affmap_test/target", 1, [&](const geometry_msgs::PointStampedConstPtr& m) { target = m; });
  maps.publish_map("relevance", {{0.1f, 0.2f, 1.0f}, {0.3f, 0.2f, 1.1f}}, {{230, 25, 75}, {0, 0, 0}},
                   {0.9f, 0.1f}, "kinect2_rgb_optical_frame", 12.5);
  maps.publish_target({0.1f, 0.2f, 1.0f}, "kinect2_rgb_optical_frame", 12.5);
  for (int i = 0; i < 300 && (!received || !target); ++i) queue.callAvailable(::ros::WallDuration(0.01));
  ASSERT_TRUE(received);
  ASSERT_TRUE(target);
  EXPECT_EQ(maps.topic("relevance"), "/affmap_test/relevance");
  EXPECT_EQ(received->width, 2u);
  EXPECT_EQ(received->header.frame_id, "kinect2_rgb_optical_frame");
  EXPECT_DOUBLE_EQ(received->header.stamp.toSec(), 12.5);
  float intensity;
  std::memcpy(&intensity, received->data.data() + 16, 4);
  EXPECT_FLOAT_EQ(intensity, 0.9f);
  EXPECT_EQ(cloud_from_message(*received).points[0].r, 230);
  EXPECT_FLOAT_EQ(static_cast<float>(target->point.z), 1.0f);
  EXPECT_THROW(maps.publish_map("Bad Name", {}, {}, {}, "x"), Error);
}

}  // namespace
}  // namespace affmap::robot::ros
