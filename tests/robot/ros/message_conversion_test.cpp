#include "robot/ros/message_conversion.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace affmap::robot::ros {
namespace {

core::Cloud grid(std::uint32_t width, std::uint32_t height) {
  core::Cloud cloud;
  cloud.width = width;
  cloud.height = height;
  cloud.frame_id = "kinect2_rgb_optical_frame";
  for (std::uint32_t i = 0; i < width * height; ++i) {
    core::Point p;
    p.x = 0.01f * i;
    p.y = -0.02f * i;
    p.z = 1.0f + 0.001f * i;
    p.r = static_cast<std::uint8_t>(i);
    p.g = static_cast<std::uint8_t>(2 * i);
    p.b = static_cast<std::uint8_t>(255 - i);
    cloud.points.push_back(p);
  }
  return cloud;
}

std::string error_of(const sensor_msgs::PointCloud2& m) {
  try {
    cloud_from_message(m);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(MessageConversion, CloudRoundTripKeepsPointsColoursGridAndFrame) {
  const core::Cloud cloud = grid(4, 3);
  const core::Cloud back = cloud_from_message(cloud_to_message(cloud));
  EXPECT_EQ(back.width, 4u);
  EXPECT_EQ(back.height, 3u);
  EXPECT_EQ(back.frame_id, "kinect2_rgb_optical_frame");
  ASSERT_EQ(back.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_EQ(back.points[i].x, cloud.points[i].x);
    EXPECT_EQ(back.points[i].z, cloud.points[i].z);
    EXPECT_EQ(back.points[i].r, cloud.points[i].r);
    EXPECT_EQ(back.points[i].g, cloud.points[i].g);
    EXPECT_EQ(back.points[i].b, cloud.points[i].b);
  }
}

TEST(MessageConversion, ReadsAUint32RgbaFieldWithPadding) {
  // PCL's PointXYZRGBA layout as the Kinect v2 bridge publishes it: x y z, pad, rgba.
  sensor_msgs::PointCloud2 m;
  m.width = 1;
  m.height = 1;
  for (const auto& [name, offset, type] : {std::tuple<const char*, int, int>{"x", 0, 7}, {"y", 4, 7},
                                          {"z", 8, 7}, {"rgba", 16, 6}}) {
    sensor_msgs::PointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    m.fields.push_back(f);
  }
  m.point_step = 32;
  m.row_step = 32;
  m.data.assign(32, 0);
  const float xyz[3] = {0.1f, 0.2f, 0.9f};
  std::memcpy(m.data.data(), xyz, 12);
  const std::uint32_t rgba = 0xff102030;
  std::memcpy(m.data.data() + 16, &rgba, 4);
  const core::Cloud cloud = cloud_from_message(m);
  EXPECT_FLOAT_EQ(cloud.points[0].z, 0.9f);
  EXPECT_EQ(cloud.points[0].r, 0x10);
  EXPECT_EQ(cloud.points[0].g, 0x20);
  EXPECT_EQ(cloud.points[0].b, 0x30);
}

TEST(MessageConversion, RejectsAnEmptyCloud) {
  sensor_msgs::PointCloud2 m = cloud_to_message(grid(2, 1));
  m.width = 0;
  EXPECT_EQ(error_of(m), "point cloud is empty (width 0 × height 1)");
}

TEST(MessageConversion, RejectsACloudOfNaNsOnly) {
  core::Cloud cloud = grid(3, 2);
  for (core::Point& p : cloud.points) p.x = p.y = p.z = NAN;
  EXPECT_EQ(error_of(cloud_to_message(cloud)), "point cloud has no point with finite x, y, z (all NaN)");
}

TEST(MessageConversion, RejectsAMissingFieldNamingItAndTheFieldsPresent) {
  sensor_msgs::PointCloud2 m = cloud_to_message(grid(2, 1));
  m.fields[2].name = "depth";
  EXPECT_EQ(error_of(m), "point cloud has no field z (fields: x, y, depth, rgb)");
}

TEST(MessageConversion, RejectsAWrongDatatypeNamingTheField) {
  sensor_msgs::PointCloud2 m = cloud_to_message(grid(2, 1));
  m.fields[1].datatype = sensor_msgs::PointField::FLOAT64;
  EXPECT_EQ(error_of(m), "point cloud field y must be FLOAT32 (7), got datatype 8");
}

TEST(MessageConversion, RejectsACloudWithoutColour) {
  sensor_msgs::PointCloud2 m = cloud_to_message(grid(2, 1));
  m.fields.pop_back();
  EXPECT_EQ(error_of(m), "point cloud has no colour field rgb or rgba (affmap's features need colour)");
}

TEST(MessageConversion, RejectsTruncatedData) {
  sensor_msgs::PointCloud2 m = cloud_to_message(grid(4, 1));
  m.data.resize(40);
  EXPECT_EQ(error_of(m), "point cloud data has 40 bytes, row_step × height = 64");
}

TEST(MessageConversion, RejectsAFieldBeyondThePoint) {
  sensor_msgs::PointCloud2 m = cloud_to_message(grid(2, 1));
  m.fields[0].offset = 14;
  EXPECT_EQ(error_of(m), "point cloud field x (offset 14) lies beyond point_step 16");
}

TEST(MessageConversion, RejectsBigEndianClouds) {
  sensor_msgs::PointCloud2 m = cloud_to_message(grid(2, 1));
  m.is_bigendian = true;
  EXPECT_NE(error_of(m).find("big-endian"), std::string::npos);
}

TEST(MessageConversion, MapHasIntensityAsTheWeight) {
  const sensor_msgs::PointCloud2 m =
      map_to_message({{1, 2, 3}, {4, 5, 6}}, {{255, 0, 0}, {0, 0, 255}}, {0.25f, 0.75f});
  ASSERT_EQ(m.fields.size(), 5u);
  EXPECT_EQ(m.fields[4].name, "intensity");
  float intensity;
  std::memcpy(&intensity, m.data.data() + m.point_step + 16, 4);
  EXPECT_FLOAT_EQ(intensity, 0.75f);
  const core::Cloud back = cloud_from_message(m);
  EXPECT_EQ(back.points[0].r, 255);
  EXPECT_EQ(back.points[1].b, 255);
  EXPECT_THROW(map_to_message({{1, 2, 3}}, {}, {0.5f}), Error);
}

TEST(MessageConversion, ImagesInBgrAreTurnedToRgbAndUnknownEncodingsNamed) {
  sensor_msgs::Image m;
  m.width = 2;
  m.height = 1;
  m.encoding = "bgr8";
  m.step = 6;
  m.data = {1, 2, 3, 4, 5, 6};
  const core::Image image = image_from_message(m);
  EXPECT_EQ(image.at(0, 0).r, 3);
  EXPECT_EQ(image.at(1, 0).b, 4);
  m.encoding = "mono16";
  try {
    image_from_message(m);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "image encoding \"mono16\" is not rgb8, bgr8, rgba8 or bgra8");
  }
}

TEST(MessageConversion, JointPositionByName) {
  sensor_msgs::JointState m;
  m.name = {"r_wrist_roll_joint", "r_gripper_joint"};
  m.position = {0.3, 0.042};
  EXPECT_DOUBLE_EQ(*joint_position(m, "r_gripper_joint"), 0.042);
  EXPECT_FALSE(joint_position(m, "l_gripper_joint"));
  m.position.pop_back();
  EXPECT_THROW(joint_position(m, "r_gripper_joint"), Error);
}

}  // namespace
}  // namespace affmap::robot::ros

namespace affmap::robot::ros {
namespace {

TEST(MessageConversion, TruthRoundTripsFieldByField) {
  const sensor_msgs::PointCloud2 m =
      truth_to_message(2, 2, {{"push", {1, 0, 0, 1}}, {"press", {0, 0, 1, 0}}, {"lift", {0, 1, 1, 0}}});
  EXPECT_EQ(truth_from_message(m, "push"), (std::vector<std::uint8_t>{1, 0, 0, 1}));
  EXPECT_EQ(truth_from_message(m, "press"), (std::vector<std::uint8_t>{0, 0, 1, 0}));
  EXPECT_EQ(truth_from_message(m, "lift"), (std::vector<std::uint8_t>{0, 1, 1, 0}));
  try {
    truth_from_message(m, "open");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "truth message has no field open");
  }
  EXPECT_THROW(truth_to_message(2, 2, {{"push", {1}}, {"press", {0, 0, 1, 0}}}), Error);
  EXPECT_THROW(truth_to_message(2, 2, {}), Error);
  // Only what the simulator was asked for: a truth of push alone has no lift.
  const sensor_msgs::PointCloud2 push_only = truth_to_message(2, 2, {{"push", {0, 1, 1, 0}}});
  EXPECT_EQ(truth_from_message(push_only, "push"), (std::vector<std::uint8_t>{0, 1, 1, 0}));
  EXPECT_THROW(truth_from_message(push_only, "lift"), Error);
}

}  // namespace
}  // namespace affmap::robot::ros
