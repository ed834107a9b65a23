#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "robot/sim/kinect_options.h"
#include "robot/sim/physics_options.h"
#include "robot/sim/sim_options.h"
#include "sim_fixtures.h"

namespace affmap::robot::sim {
namespace {

using testing::message_of;

TEST(SimOptions, DefaultsValidateAndAreAKinectV2) {
  const SimOptions o;
  EXPECT_NO_THROW(o.validate());
  EXPECT_EQ(o.kinect.width, 512);
  EXPECT_EQ(o.kinect.height, 424);
  EXPECT_DOUBLE_EQ(o.kinect.noise.depth_sigma_at_1m, 0.0015);
  EXPECT_DOUBLE_EQ(o.pacing, 0.0);
}

TEST(SimOptions, OutOfRangeValuesAreNamed) {
  KinectOptions k;
  k.fx = -1;
  EXPECT_EQ(message_of([&] { k.validate(); }), "kinect option fx must be positive, got -1");
  k = KinectOptions{};
  k.noise.flying_probability = 2;
  EXPECT_EQ(message_of([&] { k.validate(); }),
            "kinect option noise.flying_probability must be in [0, 1], got 2");
  PhysicsOptions p;
  p.gripper_max_opening = 0.5;
  EXPECT_EQ(message_of([&] { p.validate(); }),
            "physics option gripper_max_opening must be in [0.01, 0.2], got 0.5");
  SimOptions s;
  s.pacing = -1;
  EXPECT_EQ(message_of([&] { s.validate(); }), "sim option pacing must be in [0, 10], got -1");
}

TEST(SimOptions, JsonOverridesDefaultsAndRejectsUnknownKeys) {
  const auto j = nlohmann::json::parse(
      R"({"seed": 7, "kinect": {"width": 256, "cx": 127.5, "noise": {"colour_sigma": 0}},
          "physics": {"push_travel": 0.1}})");
  const SimOptions o = sim_options_from_json(j);
  EXPECT_EQ(o.seed, 7u);
  EXPECT_EQ(o.kinect.width, 256);
  EXPECT_DOUBLE_EQ(o.kinect.noise.colour_sigma, 0.0);
  EXPECT_DOUBLE_EQ(o.physics.push_travel, 0.1);
  EXPECT_EQ(o.truth_budget, 24);
  EXPECT_EQ(sim_options_from_json(nlohmann::json::parse(R"({"truth_budget": 0})")).truth_budget, 0);
  EXPECT_EQ(message_of([] { sim_options_from_json(nlohmann::json::parse(R"({"truth_budget": -2})")); }),
            "sim option truth_budget must be in [0, 100000], got -2");
  EXPECT_EQ(message_of([] { sim_options_from_json(nlohmann::json::parse(R"({"sed": 1})")); }),
            "unknown sim option \"sed\" (expected seed, pacing, frame_period, truth_budget, truth_at, kinect, physics)");
  EXPECT_EQ(o.truth_at, TruthAt::points);
  EXPECT_EQ(sim_options_from_json(nlohmann::json::parse(R"({"truth_at": "targets"})")).truth_at, TruthAt::targets);
  EXPECT_EQ(message_of([] { sim_options_from_json(nlohmann::json::parse(R"({"truth_at": "centre"})")); }),
            "sim option truth_at must be \"points\" or \"targets\", got \"centre\"");
  EXPECT_EQ(message_of([] { sim_options_from_json(nlohmann::json::parse(R"({"truth_at": 1})")); }),
            "sim option truth_at must be a string");
  EXPECT_EQ(message_of([] { sim_options_from_json(nlohmann::json::parse(R"({"seed": -1})")); }),
            "sim option seed must be a non-negative integer");
  EXPECT_EQ(message_of([] { sim_options_from_json(nlohmann::json::parse(R"({"truth_budget": 1.5})")); }),
            "sim option truth_budget must be an integer");
  EXPECT_EQ(message_of([] { sim_options_from_json(nlohmann::json::parse(R"({"frame_period": 0})")); }),
            "sim option frame_period must be in (0, 10], got 0");
  EXPECT_EQ(message_of([] { sim_options_from_json(nlohmann::json::parse(R"([1])")); }),
            "sim options must be a JSON object");
  EXPECT_EQ(message_of([] { physics_options_from_json(nlohmann::json::parse(R"({"push_force": "x"})")); }),
            "physics option push_force must be a number");
  EXPECT_EQ(message_of([] { physics_options_from_json(nlohmann::json::parse(R"({"push_force": 900})")); }),
            "physics option push_force must be in [0.5, 500], got 900");
  EXPECT_EQ(message_of([] { physics_options_from_json(nlohmann::json::parse(R"({"left_shoulder": [1, 2]})")); }),
            "physics option left_shoulder must be [x, y, z]");
  EXPECT_DOUBLE_EQ(physics_options_from_json(nlohmann::json::parse(R"({"right_shoulder": [0.1, -0.2, 0.3]})"))
                       .right_shoulder.y(),
                   -0.2);
  EXPECT_EQ(message_of([] { kinect_options_from_json(nlohmann::json::parse(R"({"noise": {"sigma": 1}})")); }),
            "unknown kinect option \"noise.sigma\" (expected min_range, max_range, depth_sigma_at_1m, "
            "quantisation, edge_jump, flying_probability, grazing_start_deg, grazing_end_deg, dark_luminance, "
            "colour_sigma)");
  EXPECT_EQ(message_of([] { physics_options_from_json(nlohmann::json::parse(R"({"reach": 1})")); }),
            "unknown physics option \"reach\" (expected timestep, settle_seconds, rest_speed, tip_radius, "
            "servo_stiffness, push_force, lift_force, gripper_max_opening, grip_force, finger_friction, "
            "approach_distance, push_travel, push_depth, push_scatter, press_depth, button_stiffness, "
            "button_travel, press_activation, grasp_depth, lift_height, min_reach, max_reach, arm_speed, "
            "overhead_seconds, left_shoulder, right_shoulder)");
  EXPECT_EQ(message_of([] { kinect_options_from_json(nlohmann::json::parse(R"({"width": 4})")); }),
            "kinect option width must be in [8, 4096], got 4");
  EXPECT_EQ(message_of([] { kinect_options_from_json(nlohmann::json::parse(R"({"fx": "wide"})")); }),
            "kinect option fx must be a number");
  EXPECT_EQ(message_of([] { kinect_options_from_json(nlohmann::json::parse(R"({"position": [1, 2]})")); }),
            "kinect option position must be [x, y, z]");
  EXPECT_EQ(message_of([] { kinect_options_from_json(nlohmann::json::parse(R"({"zoom": 2})")); }),
            "unknown kinect option \"zoom\" (expected width, height, fx, fy, cx, cy, position, look_at, noise)");
  EXPECT_DOUBLE_EQ(kinect_options_from_json(nlohmann::json::parse(R"({"look_at": [0, 1, 0.5]})")).look_at.y(), 1.0);
}

}  // namespace
}  // namespace affmap::robot::sim
