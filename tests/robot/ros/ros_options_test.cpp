#include "robot/ros/ros_options.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace affmap::robot::ros {
namespace {

std::string error_of(const nlohmann::json& json) {
  try {
    ros_options_from_json(json);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(RosOptions, DefaultsValidateAndThePr2ConfigLoads) {
  EXPECT_NO_THROW(RosOptions{}.validate());
  const RosOptions o = load_ros_options(default_ros_config_path());
  EXPECT_EQ(o.cloud_topic, "/kinect2/qhd/points");
  EXPECT_EQ(o.base_frame, "base_link");
  EXPECT_EQ(o.action, "/affmap/primitive");
}

TEST(RosOptions, UnknownKeyIsNamed) {
  const std::string e = error_of({{"cloud_topik", "/x"}});
  EXPECT_EQ(e.rfind("unknown ros option \"cloud_topik\" (expected ", 0), 0u) << e;
  EXPECT_NE(e.find("cloud_topic"), std::string::npos);
}

TEST(RosOptions, BadValuesAreNamed) {
  EXPECT_EQ(error_of({{"observe_timeout", 0}}),
            "ros option observe_timeout must be a positive number of seconds, got 0.000000");
  EXPECT_EQ(error_of({{"truth_timeout", -1}}),
            "ros option truth_timeout must be a positive number of seconds, got -1.000000");
  EXPECT_EQ(error_of({{"cloud_topic", 3}}), "ros option cloud_topic must be a string");
  EXPECT_EQ(error_of({{"base_frame", ""}}), "ros option base_frame must be a ROS name without spaces, got \"\"");
  EXPECT_EQ(error_of({{"max_tilt", 2}}), "ros option max_tilt must be in [0, pi/2] radians, got 2.000000");
}

TEST(RosOptions, OverridesKeepTheBase) {
  RosOptions base;
  base.cloud_topic = "/camera/points";
  const RosOptions o = ros_options_from_json({{"settle_time", 1.5}}, base);
  EXPECT_EQ(o.cloud_topic, "/camera/points");
  EXPECT_DOUBLE_EQ(o.settle_time, 1.5);
}

TEST(RosOptions, AMissingFileIsNamed) {
  EXPECT_THROW(
      {
        try {
          load_ros_options("/nonexistent/pr2.json");
        } catch (const Error& e) {
          EXPECT_STREQ(e.what(), "cannot open the ROS config /nonexistent/pr2.json");
          throw;
        }
      },
      Error);
}

}  // namespace
}  // namespace affmap::robot::ros
