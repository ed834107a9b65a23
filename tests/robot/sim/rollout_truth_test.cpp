// The ground truth of push and lift is what the robot's primitive does in
// the scene as it is (a MuJoCo rollout), and the experimenter does not leave
// an object pinned against a fixed one.

#include "robot/sim/rollout_truth.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim_fixtures.h"

namespace affmap::robot::sim {
namespace {

using core::Primitive;
using testing::action_at;
using testing::object;

/// A table with a fixed wall across its back (front face at x = 0.70), a
/// cube pressed against the wall, a free cube, a heavy one and a wide box.
Scene wall_scene(ResetPolicy policy, bool with_pinned = true) {
  auto j = nlohmann::json::parse(R"({"name": "wall", "workspace": {"min": [0.4, -0.4], "max": [0.75, 0.4]},
    "objects": [
      {"name": "table", "fixed": true, "position": [0.6, 0, 0], "parts": [
        {"shape": "box", "size": [0.5, 1.0, 0.72], "position": [0, 0, 0.36], "colour": [180, 150, 110]}]},
      {"name": "wall", "fixed": true, "position": [0.72, 0, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.8, 0.2], "position": [0, 0, 0.1], "colour": [150, 150, 160]}]},
      {"name": "pinned", "position": [0.678, 0.1, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [200, 60, 60]}]},
      {"name": "free", "position": [0.5, -0.1, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [60, 60, 200]}]},
      {"name": "heavy", "mass": 6.0, "friction": 0.6, "position": [0.5, 0.25, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [60, 200, 60]}]},
      {"name": "wide", "position": [0.5, -0.3, 0.72], "parts": [
        {"shape": "box", "size": [0.12, 0.12, 0.04], "position": [0, 0, 0.02], "colour": [200, 200, 60]}]}]})");
  j["reset"] = to_string(policy);
  if (!with_pinned) {
    j["objects"].erase(2);
    j["objects"][2]["position"][0] = 0.62;  // "free", 6 cm from the wall
  }
  return scene_from_json(j);
}

SurfacePoint on(const Scene& scene, const std::string& name, const Eigen::Vector3f& offset) {
  const int i = scene.find(name);
  const SceneObject& o = scene.objects[static_cast<std::size_t>(i)];
  return {i, 0, o.pose.translation() + offset};
}

constexpr float kHalf = 0.02f;

TEST(RolloutTruth, IsWhereThePushMovesTheObjectNotWhereTheObjectIsMovable) {
  const Scene scene = wall_scene(ResetPolicy::leave);
  const World world(scene, PhysicsOptions{});
  RolloutTruth truth{PhysicsOptions{}};
  const std::vector<SurfacePoint> points = {
      on(scene, "pinned", {-kHalf, 0, kHalf}),          // front face: the stroke drives it into the wall
      on(scene, "pinned", {0, 0, 2 * kHalf}),           // top: the stroke goes away from the robot, into the wall
      on(scene, "pinned", {0, -kHalf, kHalf}),          // right side: the stroke runs along the wall
      on(scene, "free", {-kHalf, 0, kHalf}),            // front face of a free cube
      on(scene, "free", {0, 0, 2 * kHalf}),             // its top
      on(scene, "heavy", {-kHalf, 0, kHalf}),           // too heavy for the arm
      {scene.find("table"), 0, {0.45f, 0.0f, 0.72f}},   // the table
      {-1, 0, {0.0f, 0.0f, 0.0f}}};                     // on nothing
  EXPECT_EQ(truth.push(world, scene, points), (std::vector<std::uint8_t>{0, 0, 1, 1, 1, 0, 0, 0}));
  // Asked again about the same scene, it remembers: no new rollout.
  const std::size_t rollouts = truth.rollouts();
  EXPECT_GT(rollouts, 5u);
  truth.push(world, scene, points);
  EXPECT_EQ(truth.rollouts(), rollouts);
  // The world it was asked about is left as it was.
  EXPECT_EQ(world.pose(static_cast<std::size_t>(scene.find("free"))).matrix(),
            World(scene, PhysicsOptions{}).pose(static_cast<std::size_t>(scene.find("free"))).matrix());
}

TEST(RolloutTruth, AWideObjectsFaceIsDecidedWhereThePushLands) {
  // A tray wider than the gripper opens, and a fixed post in front of the
  // left half of its front face: a push there meets the post, one at the
  // right half moves the tray. The face is one kind and one direction.
  const Scene scene = scene_from_json(nlohmann::json::parse(R"({"name": "post", "reset": "leave",
    "workspace": {"min": [0.4, -0.4], "max": [0.75, 0.4]},
    "objects": [
      {"name": "table", "fixed": true, "position": [0.6, 0, 0], "parts": [
        {"shape": "box", "size": [0.5, 1.0, 0.72], "position": [0, 0, 0.36], "colour": [180, 150, 110]}]},
      {"name": "post", "fixed": true, "position": [0.41, -0.035, 0.72], "parts": [
        {"shape": "box", "size": [0.02, 0.07, 0.12], "position": [0, 0, 0.06], "colour": [150, 150, 160]}]},
      {"name": "tray", "position": [0.5, 0.0, 0.72], "parts": [
        {"shape": "box", "size": [0.12, 0.16, 0.04], "position": [0, 0, 0.02], "colour": [200, 200, 60]}]}]})"));
  const World world(scene, PhysicsOptions{});
  RolloutTruth truth{PhysicsOptions{}};
  const std::vector<SurfacePoint> points = {on(scene, "tray", {-0.06f, -0.05f, kHalf}),   // behind the post
                                            on(scene, "tray", {-0.06f, -0.04f, kHalf}),
                                            on(scene, "tray", {-0.06f, 0.05f, kHalf}),    // in the open
                                            on(scene, "tray", {-0.06f, 0.06f, kHalf})};
  EXPECT_EQ(truth.push(world, scene, points), (std::vector<std::uint8_t>{0, 0, 1, 1}));
}

TEST(RolloutTruth, LiftIsWhatTheGripperHolds) {
  const Scene scene = wall_scene(ResetPolicy::leave);
  const World world(scene, PhysicsOptions{});
  RolloutTruth truth{PhysicsOptions{}};
  const std::vector<SurfacePoint> points = {on(scene, "free", {0, 0, 2 * kHalf}),    // 4 cm and light
                                            on(scene, "heavy", {0, 0, 2 * kHalf}),   // 6 kg
                                            on(scene, "wide", {0, 0, 2 * kHalf}),    // wider than the gripper opens
                                            {scene.find("table"), 0, {0.45f, 0.0f, 0.72f}}};
  EXPECT_EQ(truth.lift(world, scene, points), (std::vector<std::uint8_t>{1, 0, 0, 0}));
}

TEST(RolloutTruth, PressIsWhereThePressSwitchesACap) {
  const Scene scene = testing::kitchen();
  const World world(scene, PhysicsOptions{});
  RolloutTruth truth{PhysicsOptions{}};
  const int panel = scene.find("button_panel");
  const SceneObject& p = scene.objects[static_cast<std::size_t>(panel)];
  std::vector<SurfacePoint> points;
  for (std::size_t i = 0; i < p.parts.size(); ++i) {
    if (p.parts[i].role == PartRole::cap) points.push_back({panel, i, p.part_world_box(i).center()});
  }
  ASSERT_EQ(points.size(), 5u);
  points.push_back({panel, 0, {0.785f, -0.05f, 0.80f}});  // the board
  // The first cap has a stack of mugs 14 cm in front of it: the level hand
  // meets them before it reaches the cap.
  EXPECT_EQ(truth.press(world, scene, points), (std::vector<std::uint8_t>{0, 1, 1, 1, 1, 0}));
  EXPECT_EQ(truth.rollouts(), 5u);  // one per cap
  const nlohmann::json saved = nlohmann::json::parse(truth.state().dump());
  // The mugs nudged: the caps they stand in front of are asked again.
  Scene after = scene;
  for (const char* mug : {"mug_1", "mug_2", "mug_3"}) {
    after.objects[static_cast<std::size_t>(after.find(mug))].pose.translation().y() += 0.01f;
  }
  truth.forget(scene, after);
  truth.press(world, scene, points);
  EXPECT_EQ(truth.rollouts(), 7u) << "the two caps nearest the mugs, and none farther along the panel";
  RolloutTruth resumed{PhysicsOptions{}};
  resumed.restore(saved);
  EXPECT_EQ(resumed.press(world, scene, points), (std::vector<std::uint8_t>{0, 1, 1, 1, 1, 0}));
  EXPECT_EQ(resumed.rollouts(), 0u);
}

TEST(RolloutTruth, ForgetsOnlyWhatIsNearAChangeAndResumesFromItsState) {
  Scene scene = wall_scene(ResetPolicy::leave);
  const World world(scene, PhysicsOptions{});
  RolloutTruth truth{PhysicsOptions{}};
  const std::vector<SurfacePoint> points = {on(scene, "free", {-kHalf, 0, kHalf}), on(scene, "heavy", {-kHalf, 0, kHalf}),
                                            on(scene, "pinned", {-kHalf, 0, kHalf})};
  const std::vector<std::uint8_t> first = truth.push(world, scene, points);
  const nlohmann::json saved = nlohmann::json::parse(truth.state().dump());
  // "heavy" moved 1 cm: it and what is within 12 cm of it are asked again;
  // "free", 35 cm away, is not.
  Scene after = scene;
  after.objects[static_cast<std::size_t>(after.find("heavy"))].pose.translation().x() += 0.01f;
  truth.forget(scene, after);
  std::size_t before = truth.rollouts();
  truth.push(world, scene, points);
  EXPECT_EQ(truth.rollouts() - before, 1u) << "heavy's front and nothing else";
  // A restored truth answers from what it remembered.
  RolloutTruth resumed{PhysicsOptions{}};
  resumed.restore(saved);
  EXPECT_EQ(resumed.push(world, scene, points), first);
  EXPECT_EQ(resumed.rollouts(), 0u);
  EXPECT_EQ(testing::message_of([&] { resumed.restore(nlohmann::json::object()); }).rfind("sim state: \"truth\" must hold", 0), 0u);
}

TEST(RolloutTruth, AfterTheFirstFrameABudgetOfRolloutsServesEachQuestion) {
  // Three cubes in a row along y, 5 cm apart: moving the middle one drops
  // what a push of the others' facing sides could meet.
  auto j = nlohmann::json::parse(R"({"name": "row", "objects": [
      {"name": "table", "fixed": true, "position": [0.6, 0, 0], "parts": [
        {"shape": "box", "size": [0.5, 1.0, 0.72], "position": [0, 0, 0.36], "colour": [180, 150, 110]}]},
      {"name": "a", "position": [0.5, -0.09, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [200, 60, 60]}]},
      {"name": "b", "position": [0.5, 0.0, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [60, 200, 60]}]},
      {"name": "c", "position": [0.5, 0.09, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [60, 60, 200]}]}]})");
  Scene scene = scene_from_json(j);
  const World world(scene, PhysicsOptions{});
  RolloutTruth truth(PhysicsOptions{}, 1);
  const std::vector<SurfacePoint> points = {on(scene, "a", {0, kHalf, kHalf}), on(scene, "b", {-kHalf, 0, kHalf}),
                                            on(scene, "c", {0, -kHalf, kHalf})};
  const std::vector<std::uint8_t> first = truth.push(world, scene, points);  // the first frame: all of it
  EXPECT_EQ(truth.rollouts(), 3u);
  Scene after = scene;
  after.objects[static_cast<std::size_t>(after.find("b"))].pose.translation().x() += 0.01f;
  truth.forget(scene, after);
  // b moved itself: asked again whatever the budget (which it uses up); a
  // and c only lost their answers to b's move: they answer as they did, and
  // are asked again one per question.
  EXPECT_EQ(truth.push(world, scene, points), first);
  EXPECT_EQ(truth.rollouts(), 3u + 1u);
  EXPECT_EQ(truth.push(world, scene, points), first);
  EXPECT_EQ(truth.rollouts(), 3u + 2u);
  EXPECT_EQ(truth.push(world, scene, points), first);
  EXPECT_EQ(truth.rollouts(), 3u + 3u);
  EXPECT_EQ(truth.push(world, scene, points), first);
  EXPECT_EQ(truth.rollouts(), 3u + 3u);  // all answered now
  // The waiting answers are part of the state.
  RolloutTruth waiting(PhysicsOptions{}, 1);
  truth.forget(scene, after);
  waiting.restore(nlohmann::json::parse(truth.state().dump()));
  EXPECT_EQ(waiting.state(), truth.state());
}

TEST(RolloutTruth, TheSimRobotsTruthFollowsIt) {
  SimRobot robot(wall_scene(ResetPolicy::leave), SimOptions{});
  const core::Observation obs = robot.observe();
  const std::vector<std::uint8_t> truth = robot.ground_truth("push", obs.cloud);
  const std::vector<int> labels = robot.object_labels(obs.cloud);
  const int pinned = robot.scene().find("pinned"), free = robot.scene().find("free");
  std::size_t pinned_points = 0, pinned_true = 0, free_points = 0, free_true = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (labels[i] == pinned) ++pinned_points, pinned_true += truth[i];
    if (labels[i] == free) ++free_points, free_true += truth[i];
  }
  ASSERT_GT(pinned_points, 100u);
  ASSERT_GT(free_points, 100u);
  EXPECT_EQ(free_true, free_points);
  EXPECT_LT(pinned_true, pinned_points / 3);  // its sides, seen at a grazing angle, only
  // And the robot's own push there does what the truth says.
  robot.execute(action_at(robot, Primitive::push, object(robot, "pinned").pose.translation() +
                                                      Eigen::Vector3f(-kHalf, 0, kHalf), -Eigen::Vector3f::UnitX()));
  EXPECT_EQ(robot.last_effect().contact, "pinned");
  // At most the 2 mm gap to the wall closes: nothing anyone would call a push.
  for (const Eigen::Vector3f& by : robot.last_effect().moved_by) EXPECT_LT(by.norm(), 0.005f);
}

TEST(RolloutTruth, AnObjectPushedAgainstAFixedOneIsPutBackUnlessThePolicyLeavesIt) {
  for (const ResetPolicy policy : {ResetPolicy::random_free, ResetPolicy::leave}) {
    SimRobot robot(wall_scene(policy, false), SimOptions{});
    // The free cube's top, pushed away from the robot: toward the wall.
    const Eigen::Vector3f start = object(robot, "free").pose.translation();
    robot.execute(action_at(robot, Primitive::push, start + Eigen::Vector3f(0.0f, 0.0f, 2 * kHalf),
                            Eigen::Vector3f::UnitZ()));
    ASSERT_EQ(robot.last_effect().contact, "free");
    robot.observe();  // the experimenter's reset waits for the robot's look
    const Eigen::AlignedBox3f box = object(robot, "free").world_box();
    if (policy == ResetPolicy::random_free) {
      EXPECT_EQ(robot.last_effect().reset, std::vector<std::string>{"free"});
      EXPECT_LT(box.max().x(), 0.70f - 0.006f);  // not left against the wall
    } else {
      EXPECT_TRUE(robot.last_effect().reset.empty());
      EXPECT_NEAR(box.max().x(), 0.70f, 0.006f);  // stopped at the wall
      EXPECT_GT(box.min().x(), start.x() - kHalf + 0.03f);
    }
  }
}

}  // namespace
}  // namespace affmap::robot::sim
