// The ground truth of push is what the robot's push can do in the scene as
// it is, and the experimenter does not leave an object pinned against a
// fixed one.

#include "robot/sim/push_truth.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim_fixtures.h"

namespace affmap::robot::sim {
namespace {

using core::Primitive;
using testing::action_at;
using testing::object;

/// A table with a fixed wall across its back (front face at x = 0.70), a
/// cube pressed against the wall, a free cube and a cube that is not pushable.
Scene wall_scene(ResetPolicy policy, bool with_pinned = true) {
  auto j = nlohmann::json::parse(R"({"name": "wall", "workspace": {"min": [0.4, -0.4], "max": [0.75, 0.4]},
    "objects": [
      {"name": "table", "fixed": true, "position": [0.6, 0, 0], "parts": [
        {"shape": "box", "size": [0.5, 1.0, 0.72], "position": [0, 0, 0.36], "colour": [180, 150, 110]}]},
      {"name": "wall", "fixed": true, "position": [0.72, 0, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.8, 0.2], "position": [0, 0, 0.1], "colour": [150, 150, 160]}]},
      {"name": "pinned", "pushable": true, "position": [0.678, 0.1, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [200, 60, 60]}]},
      {"name": "free", "pushable": true, "position": [0.5, -0.1, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [60, 60, 200]}]},
      {"name": "heavy", "position": [0.5, 0.25, 0.72], "parts": [
        {"shape": "box", "size": [0.04, 0.04, 0.04], "position": [0, 0, 0.02], "colour": [60, 200, 60]}]}]})");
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

TEST(PushTruth, IsWhereThePushMovesTheObjectNotWhereTheObjectIsMovable) {
  const Scene scene = wall_scene(ResetPolicy::leave);
  const PushTruth truth{PhysicsOptions{}};
  const std::vector<SurfacePoint> points = {
      on(scene, "pinned", {-kHalf, 0, kHalf}),          // front face: the stroke drives it into the wall
      on(scene, "pinned", {0, 0, 2 * kHalf}),           // top: the stroke goes away from the robot, into the wall
      on(scene, "pinned", {0, -kHalf, kHalf}),          // right side: the stroke runs along the wall
      on(scene, "free", {-kHalf, 0, kHalf}),            // front face of a free cube
      on(scene, "free", {0, 0, 2 * kHalf}),             // its top
      on(scene, "heavy", {-kHalf, 0, kHalf}),           // not movable at all
      {scene.find("table"), 0, {0.45f, 0.0f, 0.72f}},   // the table
      {-1, 0, {0.0f, 0.0f, 0.0f}}};                     // on nothing
  EXPECT_EQ(truth.evaluate(scene, points), (std::vector<std::uint8_t>{0, 0, 1, 1, 1, 0, 0, 0}));
  // The scene it was asked about is left as it was.
  EXPECT_TRUE(scene.objects[static_cast<std::size_t>(scene.find("pinned"))].pose.isApprox(
      wall_scene(ResetPolicy::leave).objects[static_cast<std::size_t>(scene.find("pinned"))].pose));
}

TEST(PushTruth, TheSimRobotsTruthFollowsIt) {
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
  EXPECT_TRUE(robot.last_effect().moved.empty());
}

TEST(PushTruth, AnObjectPushedAgainstAFixedOneIsPutBackUnlessThePolicyLeavesIt) {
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
