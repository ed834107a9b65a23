#include "robot/replay/replay_robot.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "engine/perception/cloud_io.h"

namespace affmap::robot::replay {
namespace {

// A 1 m² table at z = 1 m (label 1) with a 10 cm box on it (labels 21, 22).
core::Cloud table_scene(std::uint8_t shade = 100) {
  core::Cloud c;
  for (int i = 0; i < 50; ++i) {
    for (int j = 0; j < 50; ++j) {
      core::Point p;
      p.x = -0.5f + 0.02f * float(i);
      p.y = -0.5f + 0.02f * float(j);
      const bool box = std::abs(p.x) < 0.05f && std::abs(p.y) < 0.05f;
      p.z = box ? 0.9f : 1.0f;
      p.r = p.g = p.b = shade;
      c.points.push_back(p);
      c.labels.push_back(box ? (i % 2 ? 21u : 22u) : 1u);
    }
  }
  c.width = 50;
  c.height = 50;
  return c;
}

core::Action push_at(const core::Cloud& c, std::size_t index) {
  core::Action a;
  a.primitive = core::Primitive::push;
  const core::Point& p = c.points[index];
  a.target = Eigen::Vector3f(p.x, p.y, p.z);
  return a;
}

std::size_t first_with_label(const core::Cloud& c, std::uint32_t label) {
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.labels[i] == label) return i;
  }
  return c.size();
}

TEST(ReplayRobot, PushOnAnObjectMovesThatObjectOnly) {
  ReplayRobot robot({table_scene()});
  const core::Observation before = robot.observe();
  const std::size_t on_box = first_with_label(before.cloud, 21);
  const core::Outcome out = robot.execute(push_at(before.cloud, on_box));
  EXPECT_EQ(out.status, core::OutcomeStatus::executed);
  const core::Observation after = robot.observe();
  int moved = 0, still = 0;
  for (std::size_t i = 0; i < before.cloud.size(); ++i) {
    const auto& a = before.cloud.points[i];
    const auto& b = after.cloud.points[i];
    const float d = Eigen::Vector3f(b.x - a.x, b.y - a.y, b.z - a.z).norm();
    if (before.cloud.labels[i] >= 20) {
      EXPECT_NEAR(d, 0.05f, 1e-5f);  // both parts (21, 22) of the object moved
      ++moved;
    } else {
      EXPECT_EQ(d, 0.0f);
      ++still;
    }
  }
  EXPECT_GT(moved, 0);
  EXPECT_GT(still, 0);
  EXPECT_GT(after.stamp, before.stamp);
}

TEST(ReplayRobot, PushOnTheTableChangesNothing) {
  ReplayRobot robot({table_scene()});
  const core::Observation before = robot.observe();
  robot.execute(push_at(before.cloud, first_with_label(before.cloud, 1)));
  const core::Observation after = robot.observe();
  for (std::size_t i = 0; i < before.cloud.size(); ++i) {
    EXPECT_EQ(before.cloud.points[i].z, after.cloud.points[i].z);
  }
}

TEST(ReplayRobot, ScenesAreServedInTurnAfterTheAfterView) {
  ReplayRobot robot({table_scene(10), table_scene(20), table_scene(30)});
  EXPECT_EQ(robot.observe().cloud.points[0].r, 10);
  robot.execute(push_at(table_scene(), 0));
  EXPECT_EQ(robot.observe().cloud.points[0].r, 10);  // the after view of scene 0
  EXPECT_EQ(robot.observe().cloud.points[0].r, 20);  // then the next scene
  EXPECT_EQ(robot.observe().cloud.points[0].r, 30);
  EXPECT_EQ(robot.observe().cloud.points[0].r, 10);  // cycling

  ReplayOptions random;
  random.order = ReplayOptions::Order::random;
  random.seed = 4;
  ReplayRobot a({table_scene(10), table_scene(20), table_scene(30)}, random);
  ReplayRobot b({table_scene(10), table_scene(20), table_scene(30)}, random);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(a.observe().cloud.points[0].r, b.observe().cloud.points[0].r);
}

TEST(ReplayRobot, NothingThereOrTooFarIsUnreachable) {
  ReplayRobot robot({table_scene()});
  robot.observe();
  core::Action a;
  a.target = Eigen::Vector3f(0.0f, 0.0f, 0.5f);  // in the air
  const core::Outcome air = robot.execute(a);
  EXPECT_EQ(air.status, core::OutcomeStatus::unreachable);
  EXPECT_EQ(air.reason, "no recorded surface at the target");
  a.target = Eigen::Vector3f(0.0f, 0.0f, 3.0f);
  EXPECT_EQ(robot.execute(a).reason, "target beyond the arm's reach");
  a.primitive = core::Primitive::lift;
  EXPECT_EQ(robot.execute(a).status, core::OutcomeStatus::failed);
}

TEST(ReplayRobot, TruthAndBadInput) {
  ReplayRobot robot({table_scene()});
  EXPECT_EQ(robot.push_truth({0, 1, 9, 20, 35}), (std::vector<std::uint8_t>{0, 0, 0, 1, 1}));
  core::Cloud unlabelled = table_scene();
  unlabelled.labels.clear();
  try {
    ReplayRobot bad({unlabelled});
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "replay scene 0 has no per-point labels: the replay needs them to answer actions");
  }
  EXPECT_THROW(ReplayRobot({}), Error);
  ReplayOptions o;
  o.push_distance = 0;
  try {
    o.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "replay option push_distance must be in (0, 0.5] m, got 0");
  }
}

TEST(ReplayRobot, StateRestoresThePositionInTheRecordings) {
  ReplayOptions random;
  random.order = ReplayOptions::Order::random;
  random.seed = 9;
  const std::vector<core::Cloud> scenes = {table_scene(10), table_scene(20), table_scene(30)};
  ReplayRobot a(scenes, random);
  for (int i = 0; i < 5; ++i) a.observe();
  const nlohmann::json saved = a.state();
  ReplayRobot b(scenes, random);
  b.restore_state(saved);
  for (int i = 0; i < 10; ++i) {
    const core::Observation oa = a.observe(), ob = b.observe();
    EXPECT_EQ(oa.cloud.points[0].r, ob.cloud.points[0].r);
    EXPECT_EQ(oa.stamp, ob.stamp);
  }
  EXPECT_THROW(b.restore_state({{"index", 7}, {"started", true}, {"clock", 1.0}, {"rng", saved["rng"]}}), Error);
  EXPECT_THROW(b.restore_state(nlohmann::json::object()), Error);
}

TEST(ReplayRobot, ReplaysARealMosdScene) {
  const std::string path = std::string(AFFMAP_SHARED_DATA_DIR) + "/mosd/learn6.pcd";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data at " << path;
  ReplayRobot robot({engine::perception::load_cloud(path)});
  const core::Observation before = robot.observe();
  ASSERT_EQ(before.cloud.size(), 640u * 480u);
  const std::size_t on_object = [&] {
    for (std::size_t i = 0; i < before.cloud.size(); ++i) {
      if (before.cloud.labels[i] >= 20 && before.cloud.points[i].valid()) return i;
    }
    return before.cloud.size();
  }();
  ASSERT_LT(on_object, before.cloud.size());
  EXPECT_EQ(robot.execute(push_at(before.cloud, on_object)).status, core::OutcomeStatus::executed);
  const core::Observation after = robot.observe();
  EXPECT_NE(after.cloud.points[on_object].z, before.cloud.points[on_object].z);
}

}  // namespace
}  // namespace affmap::robot::replay
