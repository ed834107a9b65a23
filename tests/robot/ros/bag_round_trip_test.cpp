// The action's messages and the clouds affmap reads go through a bag and back
// unchanged, with the type names and MD5 sums rosbag tools check.

#include <cmath>
#include <filesystem>

#include <affmap_msgs/PrimitiveAction.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include "robot/ros/message_conversion.h"

namespace affmap::robot::ros {
namespace {

class BagRoundTrip : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = std::filesystem::temp_directory_path() / ("affmap-bag-" + std::to_string(::getpid()) + ".bag");
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::filesystem::path path_;
};

TEST_F(BagRoundTrip, PrimitiveGoalResultFeedbackAndActionGoal) {
  affmap_msgs::PrimitiveGoal goal;
  goal.primitive = "lift";
  goal.target.header.frame_id = "base_link";
  goal.target.header.stamp = ::ros::Time(1000, 5);
  goal.target.point.x = 0.62;
  goal.target.point.y = -0.1;
  goal.target.point.z = 0.75;
  goal.normal.header = goal.target.header;
  goal.normal.vector.z = 1.0;
  goal.max_tilt = 0.35;
  goal.roll_tolerance = 3.0;
  goal.approach_distance = 0.08;
  goal.push_distance = 0.05;
  goal.arm = "right";
  affmap_msgs::PrimitiveResult result;
  result.status = affmap_msgs::PrimitiveResult::UNREACHABLE;
  result.reason = "right arm: waypoint 2 is 0.93 m from the shoulder";
  result.arm = "automatic";
  result.gripper_opening = NAN;
  result.shortfall = 0.065;
  result.duration = 0.25;
  affmap_msgs::PrimitiveFeedback feedback;
  feedback.phase = "approach";
  affmap_msgs::PrimitiveActionGoal action_goal;
  action_goal.goal_id.id = "affmap-1";
  action_goal.goal = goal;
  {
    rosbag::Bag bag(path_.string(), rosbag::bagmode::Write);
    bag.write("/goal", ::ros::Time(1), goal);
    bag.write("/result", ::ros::Time(2), result);
    bag.write("/feedback", ::ros::Time(3), feedback);
    bag.write("/affmap/primitive/goal", ::ros::Time(4), action_goal);
  }
  rosbag::Bag bag(path_.string(), rosbag::bagmode::Read);
  rosbag::View view(bag);
  int seen = 0;
  for (const rosbag::MessageInstance& m : view) {
    ++seen;
    if (m.getTopic() == "/goal") {
      EXPECT_EQ(m.getDataType(), "affmap_msgs/PrimitiveGoal");
      EXPECT_EQ(m.getMD5Sum(), ::ros::message_traits::md5sum<affmap_msgs::PrimitiveGoal>());
      const auto back = m.instantiate<affmap_msgs::PrimitiveGoal>();
      ASSERT_TRUE(back);
      EXPECT_EQ(*back, goal);
    } else if (m.getTopic() == "/result") {
      const auto back = m.instantiate<affmap_msgs::PrimitiveResult>();
      ASSERT_TRUE(back);
      EXPECT_EQ(back->status, affmap_msgs::PrimitiveResult::UNREACHABLE);
      EXPECT_EQ(back->reason, result.reason);
      EXPECT_TRUE(std::isnan(back->gripper_opening));
      EXPECT_DOUBLE_EQ(back->shortfall, 0.065);
      EXPECT_DOUBLE_EQ(back->duration, 0.25);
    } else if (m.getTopic() == "/feedback") {
      const auto back = m.instantiate<affmap_msgs::PrimitiveFeedback>();
      ASSERT_TRUE(back);
      EXPECT_EQ(back->phase, "approach");
    } else {
      EXPECT_EQ(m.getDataType(), "affmap_msgs/PrimitiveActionGoal");
      EXPECT_NE(m.getMessageDefinition().find("PrimitiveGoal goal"), std::string::npos);
      const auto back = m.instantiate<affmap_msgs::PrimitiveActionGoal>();
      ASSERT_TRUE(back);
      EXPECT_EQ(back->goal_id.id, "affmap-1");
      EXPECT_EQ(back->goal, goal);
    }
  }
  EXPECT_EQ(seen, 4);
}

TEST_F(BagRoundTrip, CloudsKeepTheirPointsThroughABag) {
  core::Cloud cloud;
  cloud.width = 3;
  cloud.height = 2;
  cloud.frame_id = "kinect2_rgb_optical_frame";
  for (int i = 0; i < 6; ++i) cloud.points.push_back({0.1f * i, -0.1f * i, 1.0f + i, 10, 20, std::uint8_t(i)});
  {
    rosbag::Bag bag(path_.string(), rosbag::bagmode::Write);
    sensor_msgs::PointCloud2 m = cloud_to_message(cloud);
    m.header.stamp = ::ros::Time(42, 0);
    bag.write("/kinect2/qhd/points", m.header.stamp, m);
  }
  rosbag::Bag bag(path_.string(), rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery("/kinect2/qhd/points"));
  ASSERT_EQ(view.size(), 1u);
  const auto m = view.begin()->instantiate<sensor_msgs::PointCloud2>();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->header.stamp, ::ros::Time(42, 0));
  const core::Cloud back = cloud_from_message(*m);
  ASSERT_EQ(back.size(), 6u);
  EXPECT_EQ(back.height, 2u);
  EXPECT_FLOAT_EQ(back.points[5].z, 6.0f);
  EXPECT_EQ(back.points[5].b, 5);
  EXPECT_EQ(back.frame_id, cloud.frame_id);
}

}  // namespace
}  // namespace affmap::robot::ros
