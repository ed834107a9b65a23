// The primitives on the kitchen and on small scenes, through the robot port
// (targets in the camera frame, as the engine gives them). MuJoCo does the
// physics, so the expectations are behaviours with tolerances — a pushed
// cube slides about as far as the stroke went past it — never exact poses.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim_fixtures.h"

namespace affmap::robot::sim {
namespace {

using core::Primitive;
using testing::action_at;
using testing::object;

constexpr double kLiftedThreshold = 0.005;  // the gripper detector: not fully closed

Eigen::Vector3f position(const SimRobot& robot, const std::string& name) {
  return object(robot, name).pose.translation();
}

bool moved(const Effect& e, const std::string& name) {
  return std::find(e.moved.begin(), e.moved.end(), name) != e.moved.end();
}

/// The centre of the front face of a button cap (world), the cap's index in
/// the panel's parts.
Eigen::Vector3f cap_front(const SimRobot& robot, int cap) {
  const SceneObject& panel = object(robot, "button_panel");
  int seen = 0;
  for (std::size_t i = 0; i < panel.parts.size(); ++i) {
    if (panel.parts[i].role != PartRole::cap) continue;
    if (seen++ == cap) {
      const Eigen::AlignedBox3f box = panel.part_world_box(i);
      return {box.min().x(), box.center().y(), box.center().z()};
    }
  }
  throw Error("no such cap");
}

/// The status rectangle's colour in the RGB image.
core::Rgb screen_colour(SimRobot& robot) {
  const SceneObject& screen = object(robot, "screen");
  const Eigen::Vector3f centre = screen.part_world_box(3).center();
  const auto pixel = robot.kinect().project(robot.world_from_camera().inverse(Eigen::Isometry) * centre);
  if (!pixel) throw Error("screen not in view");
  return robot.observe().rgb->at(pixel->x(), pixel->y());
}

bool green(core::Rgb c) { return c.g > 120 && c.r < 90; }
bool red(core::Rgb c) { return c.r > 120 && c.g < 90; }

TEST(Physics, PushSlidesAnObjectAlongThePush) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  const Eigen::Vector3f before = position(robot, "wooden_cube_2");
  // The cube's face toward the robot, halfway up.
  const core::Outcome outcome = robot.execute(action_at(
      robot, Primitive::push, before + Eigen::Vector3f(-0.023f, 0.0f, 0.022f), -Eigen::Vector3f::UnitX()));
  EXPECT_EQ(outcome.status, core::OutcomeStatus::executed);
  EXPECT_EQ(outcome.arm, core::Arm::left);  // target at y = 0.02 ≥ 0
  EXPECT_GT(outcome.duration, 2.0);
  EXPECT_EQ(robot.last_effect().contact, "wooden_cube_2");
  const Eigen::Vector3f after = position(robot, "wooden_cube_2");
  EXPECT_GT(after.x() - before.x(), 0.05f);  // the stroke goes 8 cm past the target
  EXPECT_LT(after.x() - before.x(), 0.12f);
  EXPECT_NEAR(after.y(), before.y(), 0.04f);
  EXPECT_NEAR(after.z(), before.z(), 0.002f);  // still on the table
  EXPECT_EQ(robot.last_effect().moved, std::vector<std::string>{"wooden_cube_2"});
  ASSERT_EQ(robot.last_effect().moved_by.size(), 1u);
  EXPECT_TRUE(robot.last_effect().moved_by[0].isApprox(after - before, 1e-3f));
  const std::string text = to_string(Primitive::push, robot.last_effect());
  EXPECT_EQ(text.rfind("push executed by the left arm in ", 0), 0u) << text;
  EXPECT_NE(text.find("; touched wooden_cube_2; moved wooden_cube_2 by (+0.0"), std::string::npos) << text;
}

TEST(Physics, PushOnTheTableOrAButtonHousingMovesNothing) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  const float top = 0.72f;
  robot.execute(action_at(robot, Primitive::push, {0.44f, -0.02f, top}, Eigen::Vector3f::UnitZ()));
  EXPECT_EQ(robot.last_effect().outcome.status, core::OutcomeStatus::executed);
  EXPECT_TRUE(robot.last_effect().moved.empty()) << robot.last_effect().moved.front();
  // The white housing around the yellow cap, beside the cap.
  const Eigen::Vector3f housing = cap_front(robot, 2) + Eigen::Vector3f(0.012f, 0.028f, 0.028f);
  robot.execute(action_at(robot, Primitive::push, housing, -Eigen::Vector3f::UnitX()));
  EXPECT_EQ(robot.last_effect().contact, "button_panel");
  EXPECT_TRUE(robot.last_effect().moved.empty());
  EXPECT_FALSE(robot.last_effect().pressed);
}

TEST(Physics, PushingTheNestedBowlsAtTheirRimsMovesThem) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  const Eigen::Vector3f top = position(robot, "bowl_3");
  robot.execute(action_at(robot, Primitive::push, top + Eigen::Vector3f(-0.069f, 0.0f, 0.054f),
                          -Eigen::Vector3f::UnitX()));
  const std::string touched = robot.last_effect().contact;
  ASSERT_EQ(touched.rfind("bowl_", 0), 0u) << touched;
  const Eigen::Vector3f before = object(testing::kitchen(), touched).pose.translation();
  EXPECT_GT((position(robot, touched) - before).norm(), 0.01f) << to_string(Primitive::push, robot.last_effect());
  for (const char* bowl : {"bowl_1", "bowl_2", "bowl_3"}) {
    EXPECT_GE(position(robot, bowl).z(), 0.72f - 0.002f) << bowl;  // in a bowl, or on the table
  }
}

TEST(Physics, PushingTheBottomMugCarriesTheStack) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  const Eigen::Vector3f mug = position(robot, "mug_1");
  const Eigen::Vector3f top = position(robot, "mug_3");
  robot.execute(action_at(robot, Primitive::push, mug + Eigen::Vector3f(-0.04f, 0.0f, 0.04f),
                          -Eigen::Vector3f::UnitX()));
  EXPECT_EQ(robot.last_effect().contact, "mug_1");
  EXPECT_GT((position(robot, "mug_1") - mug).norm(), 0.05f);
  EXPECT_GT((position(robot, "mug_3") - top).norm(), 0.05f);
  EXPECT_NEAR(position(robot, "mug_3").z(), top.z(), 0.005f);  // still on top
}

TEST(Physics, PressOnACapTurnsTheScreenGreenAndOnTheHousingDoesNot) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  EXPECT_TRUE(red(screen_colour(robot)));
  robot.execute(action_at(robot, Primitive::press, cap_front(robot, 1) + Eigen::Vector3f(0, 0.004f, -0.003f),
                          -Eigen::Vector3f::UnitX()));
  EXPECT_EQ(robot.last_effect().outcome.status, core::OutcomeStatus::executed);
  EXPECT_TRUE(robot.last_effect().pressed);
  EXPECT_TRUE(green(screen_colour(robot)));
  // The next primitive lasts longer than the screen stays green.
  const Eigen::Vector3f housing = cap_front(robot, 2) + Eigen::Vector3f(0.012f, 0.028f, 0.028f);
  robot.execute(action_at(robot, Primitive::press, housing, -Eigen::Vector3f::UnitX()));
  EXPECT_EQ(robot.last_effect().contact, "button_panel");
  EXPECT_FALSE(robot.last_effect().pressed);
  EXPECT_TRUE(red(screen_colour(robot)));
  // The square cap, pressed from above (the wrong axis), does nothing.
  robot.execute(action_at(robot, Primitive::press, cap_front(robot, 4) + Eigen::Vector3f(0.006f, 0, 0.018f),
                          Eigen::Vector3f::UnitZ()));
  EXPECT_FALSE(robot.last_effect().pressed);
  // Every cap activates when pressed square on, but the first: the hand,
  // held level into the panel, meets the stack of mugs 14 cm in front of it.
  for (int cap = 1; cap < 5; ++cap) {
    robot.execute(action_at(robot, Primitive::press, cap_front(robot, cap), -Eigen::Vector3f::UnitX()));
    EXPECT_TRUE(robot.last_effect().pressed) << "cap " << cap << ": " << robot.last_effect().outcome.reason;
  }
  robot.execute(action_at(robot, Primitive::press, cap_front(robot, 0), -Eigen::Vector3f::UnitX()));
  EXPECT_FALSE(robot.last_effect().pressed);
  EXPECT_EQ(robot.last_effect().contact.rfind("mug_", 0), 0u) << robot.last_effect().contact;
}

TEST(Physics, WaitingLetsTheScreenTurnBackToRed) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  robot.execute(action_at(robot, Primitive::press, cap_front(robot, 1), -Eigen::Vector3f::UnitX()));
  ASSERT_TRUE(robot.last_effect().pressed);
  EXPECT_TRUE(green(screen_colour(robot)));
  EXPECT_TRUE(robot.wait(1.0));
  EXPECT_TRUE(green(screen_colour(robot)));
  EXPECT_TRUE(robot.wait(robot.scene().screen.active_seconds));
  EXPECT_TRUE(red(screen_colour(robot)));
  EXPECT_THROW(robot.wait(-1.0), Error);
}

TEST(Physics, APressOnTheBoardBelowACapLeavesTheCapAlone) {
  // The finger is held level into a face: what is above the target (a cap
  // 6 cm higher) is not pressed by the finger's shaft.
  SimRobot robot(testing::kitchen(), SimOptions{});
  const Eigen::Vector3f below = cap_front(robot, 2) + Eigen::Vector3f(0.042f, 0.0f, -0.06f);
  const core::Outcome outcome =
      robot.execute(action_at(robot, Primitive::press, below, -Eigen::Vector3f::UnitX()));
  ASSERT_EQ(outcome.status, core::OutcomeStatus::executed) << outcome.reason;
  EXPECT_EQ(robot.last_effect().contact, "button_panel");
  EXPECT_FALSE(robot.last_effect().pressed);
  EXPECT_TRUE(red(screen_colour(robot)));
}

TEST(Physics, LiftHoldsACubeAcrossItsWidthAndPutsItBackWhereItWas) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  const Eigen::Vector3f cube = position(robot, "wooden_cube_1");
  const core::Outcome lifted =
      robot.execute(action_at(robot, Primitive::lift, cube + Eigen::Vector3f(0, 0, 0.045f), Eigen::Vector3f::UnitZ()));
  EXPECT_EQ(lifted.status, core::OutcomeStatus::executed) << lifted.reason;
  EXPECT_EQ(robot.last_effect().contact, "wooden_cube_1");
  ASSERT_TRUE(lifted.gripper_opening.has_value());
  EXPECT_NEAR(*lifted.gripper_opening, 0.045, 0.005);  // the pads give a little under the grip
  EXPECT_GT(*lifted.gripper_opening, kLiftedThreshold);
  EXPECT_DOUBLE_EQ(*robot.observe().gripper_opening, *lifted.gripper_opening);
  const Eigen::Vector3f after = position(robot, "wooden_cube_1");
  EXPECT_LT((after - cube).head<2>().norm(), 0.02f);  // put down where it was taken
  EXPECT_NEAR(after.z(), cube.z(), 0.002f);
}

TEST(Physics, LiftInTheMiddleOfABowlClosesOnNothing) {
  SimRobot robot(load_scene(scene_path("tabletop")), SimOptions{});
  // Over the middle of the bowl the fingers go down into it and meet
  // nothing they can close on: it is far wider than the gripper opens.
  const Eigen::Vector3f middle = position(robot, "bowl_1") + Eigen::Vector3f(0.0f, 0.0f, 0.055f);
  const core::Outcome inside = robot.execute(action_at(robot, Primitive::lift, middle, Eigen::Vector3f::UnitZ()));
  EXPECT_EQ(inside.status, core::OutcomeStatus::executed) << inside.reason;
  ASSERT_TRUE(inside.gripper_opening.has_value());
  EXPECT_LT(*inside.gripper_opening, kLiftedThreshold);
  EXPECT_GE(*inside.gripper_opening, 0.0);
}

TEST(Physics, AGripperClosedOnNothingReadsZeroNotANegativeOpening) {
  // Pads that meet read about 2 µm here; closing while the arm moves, they
  // can interpenetrate in the contact solver and the slides sum to a few
  // micrometres below 0, which failed 4 of 16 lift runs on the evaluation
  // scenes. The opening reported is what an encoder reads: never below 0,
  // and below the lifted threshold when nothing is held.
  int closed_on_nothing = 0;
  for (float x = 0.40f; x <= 0.62f; x += 0.04f) {
    for (float y = -0.20f; y <= 0.10f; y += 0.06f) {
      SimRobot robot(load_scene(scene_path("tabletop")), SimOptions{});
      const core::Outcome lift = robot.execute(
          action_at(robot, Primitive::lift, Eigen::Vector3f(x, y, 0.72f), Eigen::Vector3f::UnitZ()));
      if (!lift.gripper_opening) continue;
      EXPECT_GE(*lift.gripper_opening, 0.0) << "lift at " << x << ", " << y;
      closed_on_nothing += *lift.gripper_opening < kLiftedThreshold;
    }
  }
  EXPECT_GT(closed_on_nothing, 10);
}

/// A table, a light cube and a heavy block (6 kg of iron, 5 cm wide).
Scene heavy_scene() {
  return scene_from_json(nlohmann::json::parse(R"({"name": "heavy", "objects": [
      {"name": "table", "fixed": true, "position": [0.6, 0, 0], "parts": [
        {"shape": "box", "size": [0.5, 1.0, 0.72], "position": [0, 0, 0.36], "colour": [180, 150, 110]}]},
      {"name": "block", "mass": 6.0, "friction": 0.6, "position": [0.55, 0.15, 0.72], "parts": [
        {"shape": "box", "size": [0.05, 0.05, 0.08], "position": [0, 0, 0.04], "colour": [60, 60, 70]}]},
      {"name": "cube", "position": [0.55, -0.15, 0.72], "parts": [
        {"shape": "box", "size": [0.05, 0.05, 0.08], "position": [0, 0, 0.04], "colour": [200, 160, 110]}]}]})"));
}

TEST(Physics, AHeavyObjectStallsThePushAndTheLiftWhereALightOneGoes) {
  SimRobot robot(heavy_scene(), SimOptions{});
  for (const char* name : {"block", "cube"}) {
    const Eigen::Vector3f start = position(robot, name);
    robot.execute(action_at(robot, Primitive::push, start + Eigen::Vector3f(-0.025f, 0, 0.04f), -Eigen::Vector3f::UnitX()));
    EXPECT_EQ(robot.last_effect().contact, name);
    const float went = (position(robot, name) - start).norm();
    if (std::string(name) == "block") {
      EXPECT_LT(went, 0.005f) << "36 N of friction against a bounded push";
    } else {
      EXPECT_GT(went, 0.05f);
    }
  }
  const core::Outcome heavy = robot.execute(
      action_at(robot, Primitive::lift, position(robot, "block") + Eigen::Vector3f(0, 0, 0.08f), Eigen::Vector3f::UnitZ()));
  // The lift under the heavy block runs to its end and says how far below
  // its lift height the hand stalled: the fingers hold the block, which
  // did not rise.
  EXPECT_EQ(heavy.status, core::OutcomeStatus::executed) << heavy.reason;
  EXPECT_GT(heavy.gripper_opening.value_or(0.0), kLiftedThreshold);
  ASSERT_TRUE(heavy.shortfall);
  EXPECT_GT(*heavy.shortfall, 0.02);
  EXPECT_NE(to_string(Primitive::lift, robot.last_effect()).find("stalled"), std::string::npos);
  const core::Outcome light = robot.execute(
      action_at(robot, Primitive::lift, position(robot, "cube") + Eigen::Vector3f(0, 0, 0.08f), Eigen::Vector3f::UnitZ()));
  EXPECT_EQ(light.status, core::OutcomeStatus::executed) << light.reason;
  EXPECT_GT(light.gripper_opening.value_or(0.0), kLiftedThreshold);
  ASSERT_TRUE(light.shortfall);
  EXPECT_LE(*light.shortfall, 0.02);
}

TEST(Physics, FarTargetsAreUnreachableAndChangeNothing) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  const double t0 = robot.time();
  const core::Outcome floor = robot.execute(
      action_at(robot, Primitive::push, {1.6f, 0.3f, 0.0f}, Eigen::Vector3f::UnitZ()));
  EXPECT_EQ(floor.status, core::OutcomeStatus::unreachable);
  EXPECT_NE(floor.reason.find("left arm: waypoint"), std::string::npos) << floor.reason;
  EXPECT_NE(floor.reason.find("right arm: waypoint"), std::string::npos) << floor.reason;
  EXPECT_TRUE(robot.last_effect().moved.empty());
  EXPECT_EQ(to_string(Primitive::push, robot.last_effect()), "push unreachable: " + floor.reason);
  EXPECT_DOUBLE_EQ(robot.time(), t0);
  // The far right corner of the table is out of the left arm's reach only.
  core::Action corner = action_at(robot, Primitive::push, {0.55f, -0.55f, 0.72f}, Eigen::Vector3f::UnitZ());
  corner.arm = core::Arm::left;
  EXPECT_EQ(robot.execute(corner).status, core::OutcomeStatus::unreachable);
  corner.arm = core::Arm::automatic;
  const core::Outcome automatic = robot.execute(corner);
  EXPECT_EQ(automatic.status, core::OutcomeStatus::executed);
  EXPECT_EQ(automatic.arm, core::Arm::right);
}

TEST(Physics, APushWhoseStrokeEndIsOutOfReachIsShortenedNotRefused) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  // The screen's front: 8 cm past it is 0.93 m from the left shoulder.
  const Eigen::Vector3f front(object(robot, "screen").part_world_box(2).min().x(), 0.28f, 0.95f);
  const core::Outcome outcome = robot.execute(action_at(robot, Primitive::push, front, -Eigen::Vector3f::UnitX()));
  EXPECT_EQ(outcome.status, core::OutcomeStatus::executed) << outcome.reason;
  EXPECT_EQ(outcome.arm, core::Arm::left);
  EXPECT_EQ(robot.last_effect().contact, "screen");
  EXPECT_TRUE(robot.last_effect().moved.empty());
}

/// A table, one cube near its left edge, pushes long enough to push it off.
Scene edge_scene(ResetPolicy policy) {
  auto j = nlohmann::json::parse(R"({"name": "edge", "workspace": {"min": [0.4, -0.48], "max": [0.7, 0.48]},
    "objects": [
      {"name": "floor", "fixed": true, "position": [0, 0, 0], "parts": [
        {"shape": "box", "size": [6, 6, 0.02], "position": [0, 0, -0.01], "colour": [100, 100, 100]}]},
      {"name": "table", "fixed": true, "position": [0.6, 0, 0], "parts": [
        {"shape": "box", "size": [0.5, 1.0, 0.72], "position": [0, 0, 0.36], "colour": [180, 150, 110]}]},
      {"name": "cube", "position": [0.5, 0.45, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [200, 160, 110]}]}]})");
  j["reset"] = to_string(policy);
  return scene_from_json(j);
}

TEST(Physics, ObjectsLeavingTheWorkspaceArePutBackByThePolicy) {
  SimOptions options;
  options.physics.push_travel = 0.15;
  for (const ResetPolicy policy : {ResetPolicy::random_free, ResetPolicy::leave}) {
    SimRobot robot(edge_scene(policy), options);
    robot.execute(action_at(robot, Primitive::push, {0.5f, 0.43f, 0.74f}, -Eigen::Vector3f::UnitY()));
    const SceneObject& cube = object(robot, "cube");
    // Until the robot has looked, the cube lies where the push left it: on the floor.
    EXPECT_TRUE(robot.last_effect().reset.empty());
    EXPECT_LT(cube.pose.translation().z(), 0.1f);
    robot.observe();
    if (policy == ResetPolicy::random_free) {
      ASSERT_EQ(robot.last_effect().reset, std::vector<std::string>{"cube"});
      EXPECT_TRUE(robot.scene().workspace.contains(cube.pose.translation().head<2>()));
      EXPECT_NEAR(cube.world_box().min().z(), 0.72f, 0.002f);  // standing on the table
    } else {
      EXPECT_TRUE(robot.last_effect().reset.empty());
      EXPECT_LT(cube.pose.translation().z(), 0.1f);  // on the floor
      EXPECT_GT(cube.pose.translation().y(), 0.5f);
    }
  }
}

/// A table with a tall narrow box and two cubes in a row.
Scene tabletop() {
  return scene_from_json(nlohmann::json::parse(R"({"name": "tabletop", "objects": [
      {"name": "table", "fixed": true, "position": [0.6, 0, 0], "parts": [
        {"shape": "box", "size": [0.5, 1.0, 0.72], "position": [0, 0, 0.36], "colour": [180, 150, 110]}]},
      {"name": "post", "position": [0.55, 0.2, 0.72], "parts": [
        {"shape": "box", "size": [0.03, 0.03, 0.15], "position": [0, 0, 0.075], "colour": [200, 60, 60]}]},
      {"name": "cube_a", "position": [0.5, -0.1, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [200, 160, 110]}]},
      {"name": "cube_b", "position": [0.56, -0.1, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [200, 160, 110]}]}]})"));
}

TEST(Physics, ATallObjectPushedHighTopplesAlongThePush) {
  SimRobot robot(tabletop(), SimOptions{});
  robot.execute(action_at(robot, Primitive::push, {0.535f, 0.2f, 0.84f}, -Eigen::Vector3f::UnitX()));
  EXPECT_EQ(robot.last_effect().contact, "post");
  const Eigen::AlignedBox3f box = object(robot, "post").world_box();
  EXPECT_LT(box.sizes().z(), 0.045f);  // lying down
  EXPECT_NEAR(box.min().z(), 0.72f, 0.003f);
  EXPECT_GT(box.center().x(), 0.6f);   // fallen along the push (+x)
  // Lying down it is still grasped across its 3 cm side.
  const core::Outcome lift =
      robot.execute(action_at(robot, Primitive::lift, box.center() + Eigen::Vector3f(0, 0, 0.015f), Eigen::Vector3f::UnitZ()));
  EXPECT_EQ(robot.last_effect().contact, "post");
  EXPECT_NEAR(lift.gripper_opening.value_or(0.0), 0.03, 0.005);
}

TEST(Physics, APushedObjectKnocksItsNeighbour) {
  SimRobot robot(tabletop(), SimOptions{});
  const Eigen::Vector3f b = position(robot, "cube_b");
  robot.execute(action_at(robot, Primitive::push, {0.48f, -0.1f, 0.74f}, -Eigen::Vector3f::UnitX()));
  EXPECT_EQ(robot.last_effect().contact, "cube_a");
  EXPECT_TRUE(moved(robot.last_effect(), "cube_b"));
  EXPECT_GT(position(robot, "cube_b").x() - b.x(), 0.03f);
  // They do not interpenetrate.
  const auto common = object(robot, "cube_a").world_box().intersection(object(robot, "cube_b").world_box());
  EXPECT_TRUE(common.isEmpty() || common.sizes().minCoeff() < 0.003f);
}

TEST(Physics, TheSameSeedReplaysTheSameWorld) {
  SimOptions options;
  options.seed = 42;
  SimRobot a(testing::kitchen(), options), b(testing::kitchen(), options);
  for (SimRobot* robot : {&a, &b}) {
    robot->execute(action_at(*robot, Primitive::push, position(*robot, "locomotive_1") + Eigen::Vector3f(-0.07f, 0.02f, 0.03f),
                             -Eigen::Vector3f::UnitX()));
    robot->execute(action_at(*robot, Primitive::lift, position(*robot, "duplo_green") + Eigen::Vector3f(0, 0, 0.02f),
                             Eigen::Vector3f::UnitZ()));
  }
  for (std::size_t i = 0; i < a.scene().objects.size(); ++i) {
    EXPECT_EQ(a.scene().objects[i].pose.matrix(), b.scene().objects[i].pose.matrix()) << a.scene().objects[i].name;
  }
  EXPECT_EQ(a.observe().cloud.points.size(), b.observe().cloud.points.size());
  options.seed = 43;
  SimRobot c(testing::kitchen(), options);
  c.execute(action_at(c, Primitive::push, position(c, "locomotive_1") + Eigen::Vector3f(-0.07f, 0.02f, 0.03f),
                      -Eigen::Vector3f::UnitX()));
  EXPECT_FALSE(object(c, "locomotive_1").pose.isApprox(object(a, "locomotive_1").pose, 1e-6f));
}

}  // namespace
}  // namespace affmap::robot::sim
