// The procedural scene families (robot/sim/scene_generator.h): determinism,
// validity of each family's first scenes as the physics and the robot's
// camera see them, the held-out split, pressable caps and stable stacks.
// Every check goes through the public simulator (scene_json, SimRobot,
// World), not the generator's insides.

#include <algorithm>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "robot/sim/scene_check.h"
#include "robot/sim/scene_generator.h"
#include "sim_fixtures.h"

namespace affmap::robot::sim {
namespace {

using core::Primitive;
using testing::action_at;
using testing::message_of;

/// The arms' reach on the table (robot/sim/arm_model.h, physics_options.h).
const Eigen::AlignedBox2f kReach(Eigen::Vector2f(0.42f, -0.58f), Eigen::Vector2f(0.72f, 0.58f));

/// The scene as a file reader sees it: the generated text parsed again.
Scene reparsed(const GeneratedScene& g) { return scene_from_json(nlohmann::json::parse(g.text)); }

/// The kind an object's name says it is ("mug_3" → "mug").
std::string kind_of(const std::string& name) { return name.substr(0, name.rfind('_')); }

TEST(SceneGenerator, TheSameFamilyAndSeedGiveTheSameFileByteForByte) {
  const GeneratedScene a = generate_scene("tuning", 7);
  const GeneratedScene b = generate_scene("tuning", 7);
  EXPECT_EQ(a.text, b.text);
  EXPECT_EQ(a.name, "tuning-7");
  EXPECT_EQ(nlohmann::json::parse(a.text)["name"], "tuning-7");
  EXPECT_NE(a.text, generate_scene("tuning", 8).text);
  // Another family with the same seed is another scene.
  EXPECT_NE(a.text, generate_scene("tuning-pushlift", 7).text);
  EXPECT_NE(generate_scene("eval", 1000).text, generate_scene("novel", 1000).text);
}

TEST(SceneGenerator, RefusesUnknownFamiliesAndSeedsOutsideTheirRange) {
  EXPECT_EQ(message_of([] { generate_scene("kitchens", 3); }),
            "unknown scene family \"kitchens\" (tuning, eval, novel, tuning-pushlift, eval-pushlift, "
            "novel-pushlift)");
  EXPECT_EQ(message_of([] { generate_scene("eval", 12); }),
            "scene family eval takes seeds 1000 to 999999999, got 12");
  EXPECT_EQ(message_of([] { generate_scene("tuning", 1000); }), "scene family tuning takes seeds 1 to 999, got 1000");
}

/// The first `count` scenes of a family: each parses, the physics accepts
/// it, its movable objects stand in the arms' reach, and the robot's
/// camera (default noise) sees every one of them, every cap and the status
/// display.
void expect_valid_and_seen(const std::string& family, std::uint64_t first, int count) {
  for (std::uint64_t seed = first; seed < first + static_cast<std::uint64_t>(count); ++seed) {
    const GeneratedScene g = generate_scene(family, seed);
    SCOPED_TRACE(g.name);
    const Scene scene = reparsed(g);
    EXPECT_GE(g.objects.size(), 6u);
    EXPECT_LE(g.objects.size(), 20u);
    EXPECT_LE(g.redraws, kMaxRedraws);
    EXPECT_EQ(g.refusals.size(), static_cast<std::size_t>(g.redraws));
    for (const SceneObject& o : scene.objects) {
      if (o.fixed) continue;
      const Eigen::AlignedBox3f box = o.world_box();
      EXPECT_TRUE(kReach.contains(Eigen::AlignedBox2f(box.min().head<2>(), box.max().head<2>())))
          << o.name << " stands out of reach";
    }
    std::unique_ptr<SimRobot> robot;
    ASSERT_NO_THROW(robot = std::make_unique<SimRobot>(scene, SimOptions{})) << "the physics refuses it";
    const core::Observation frame = robot->observe();
    const std::vector<int> labels = robot->object_labels(frame.cloud);
    std::vector<int> pixels(scene.objects.size(), 0);
    for (int l : labels) {
      if (l >= 0) ++pixels[static_cast<std::size_t>(l)];
    }
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      if (scene.objects[i].fixed) continue;
      EXPECT_GE(pixels[i], 40) << scene.objects[i].name << " is hardly seen";
    }
    if (g.caps > 0) {
      const std::vector<std::uint8_t> press = robot->ground_truth("press", frame.cloud);
      EXPECT_GE(std::count(press.begin(), press.end(), 1), 20 * g.caps) << "caps hardly seen";
      EXPECT_GE(pixels[static_cast<std::size_t>(scene.find("screen"))], 1000) << "screen hardly seen";
    }
  }
}

TEST(SceneGenerator, TheFirstTuningScenesAreValidSeenAndInReach) { expect_valid_and_seen("tuning", 1, 20); }
TEST(SceneGenerator, TheFirstEvalScenesAreValidSeenAndInReach) { expect_valid_and_seen("eval", 1000, 20); }
TEST(SceneGenerator, TheFirstNovelScenesAreValidSeenAndInReach) { expect_valid_and_seen("novel", 1000, 20); }

TEST(SceneGenerator, NovelScenesHoldHeldOutKindsThatTuningAndEvalNeverDo) {
  const std::vector<std::string> held = held_out_kinds();
  ASSERT_GE(held.size(), 4u);
  const std::set<std::string> held_out(held.begin(), held.end());
  const std::vector<std::string> all = object_kinds();
  for (const std::string& k : held) EXPECT_NE(std::find(all.begin(), all.end(), k), all.end()) << k;
  std::set<std::string> seen_in_novel;
  for (std::uint64_t seed = 1000; seed < 1010; ++seed) {
    const GeneratedScene g = generate_scene("novel", seed);
    int count = 0;
    for (const GeneratedObject& o : g.objects) {
      EXPECT_EQ(o.held_out, held_out.count(o.kind) == 1) << o.name;
      EXPECT_EQ(kind_of(o.name), o.kind);
      if (o.held_out) ++count, seen_in_novel.insert(o.kind);
    }
    EXPECT_GE(count, 2) << g.name;
    EXPECT_LE(count, 4) << g.name;
  }
  EXPECT_GE(seen_in_novel.size(), 4u) << "ten novel scenes should show most held-out kinds";
  for (const char* family : {"tuning", "eval", "tuning-pushlift", "eval-pushlift"}) {
    const std::uint64_t first = scene_family(family).first_seed;
    for (std::uint64_t seed = first; seed < first + 10; ++seed) {
      const GeneratedScene g = generate_scene(family, seed);
      for (const SceneObject& o : g.scene.objects) {
        EXPECT_EQ(held_out.count(kind_of(o.name)), 0u) << g.name << ": " << o.name;
      }
    }
  }
}

TEST(SceneGenerator, PushLiftFamiliesLeaveThePanelOutOfSomeScenes) {
  int without = 0, with = 0;
  for (std::uint64_t seed = 1000; seed < 1015; ++seed) {
    const GeneratedScene g = generate_scene("eval-pushlift", seed);
    const bool panel = g.scene.find("button_panel") >= 0;
    EXPECT_EQ(panel, g.scene.find("screen") >= 0) << g.name;
    EXPECT_EQ(panel, g.caps > 0) << g.name;
    (panel ? with : without) += 1;
  }
  EXPECT_GE(without, 2);
  EXPECT_GE(with, 5);
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    EXPECT_GE(generate_scene("tuning", seed).caps, 2) << "tuning scenes always have the panel";
  }
}

/// The centre of a cap's front face and its outward axis, world frame.
std::pair<Eigen::Vector3f, Eigen::Vector3f> cap_front(const SceneObject& panel, std::size_t part) {
  const Part& cap = panel.parts[part];
  const Eigen::Isometry3f pose = panel.part_pose(part);
  const Eigen::Vector3f half = cap.shape.half_extents();
  Eigen::Index axis = 2;  // a disc's axis is its z
  if (cap.shape.kind() == ShapeKind::box) half.minCoeff(&axis);
  Eigen::Vector3f out = pose.linear().col(axis);
  // Outward: away from the board, towards the robot's side of the panel.
  if (out.dot(pose.translation() - panel.pose.translation()) < 0.0f) out = -out;
  return {pose.translation() + half[axis] * out, out};
}

bool green(core::Rgb c) { return c.g > 120 && c.r < 90; }

TEST(SceneGenerator, EveryCapOfAGeneratedPanelTurnsTheScreenGreen) {
  std::set<std::string> places;
  int scenes = 0;
  for (std::uint64_t seed = 1; scenes < 4 && seed < 40; ++seed) {
    const GeneratedScene g = generate_scene("tuning", seed);
    // Scenes with the panel somewhere new each time (a side among them).
    if (!places.insert(g.panel_place).second) continue;
    ++scenes;
    SCOPED_TRACE(g.name + ", panel at the " + g.panel_place);
    SimRobot robot(reparsed(g), SimOptions{});
    const SceneObject& panel = robot.scene().objects[static_cast<std::size_t>(robot.scene().find("button_panel"))];
    const SceneObject& screen = robot.scene().objects[static_cast<std::size_t>(robot.scene().find("screen"))];
    std::size_t status = 0;
    while (screen.parts[status].role != PartRole::status) ++status;
    const Eigen::Vector3f display = screen.part_pose(status).translation();
    const auto pixel = robot.kinect().project(robot.world_from_camera().inverse(Eigen::Isometry) * display);
    ASSERT_TRUE(pixel);
    EXPECT_FALSE(green(robot.observe().rgb->at(pixel->x(), pixel->y()))) << "green before any press";
    int caps = 0;
    for (std::size_t p = 0; p < panel.parts.size(); ++p) {
      if (panel.parts[p].role != PartRole::cap) continue;
      ++caps;
      const auto [front, out] = cap_front(panel, p);
      robot.execute(action_at(robot, Primitive::press, front, out));
      EXPECT_TRUE(robot.last_effect().pressed) << "cap part " << p << ": " << robot.last_effect().outcome.reason;
      const core::Observation seen = robot.observe();
      EXPECT_TRUE(green(seen.rgb->at(pixel->x(), pixel->y()))) << "cap part " << p;
    }
    EXPECT_EQ(caps, g.caps);
  }
  EXPECT_EQ(scenes, 4);
  EXPECT_TRUE(places.count("left side") + places.count("right side") > 0) << "no panel on a side";
}

TEST(SceneGenerator, StackedObjectsStayOnWhatTheyStandOn) {
  int stacked = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const GeneratedScene g = generate_scene("tuning", seed);
    const Scene scene = reparsed(g);
    World world(scene, PhysicsOptions{});
    world.settle(3.0);  // longer than the check's 2 s
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const SceneObject& o = scene.objects[i];
      if (o.fixed || o.support < 0 || scene.objects[static_cast<std::size_t>(o.support)].fixed) continue;
      ++stacked;
      const Eigen::Vector3d drawn = o.pose.translation().cast<double>();
      const Eigen::Vector3d now = world.pose(i).translation();
      EXPECT_LT((now - drawn).norm(), 0.01) << g.name << ": " << o.name << " slid or fell off";
      // Still above its support's base, over its footprint.
      const auto s = static_cast<std::size_t>(o.support);
      const Eigen::AlignedBox3f below = scene.objects[s].world_box();
      EXPECT_GT(now.z(), world.pose(s).translation().z()) << g.name << ": " << o.name;
      EXPECT_TRUE(now.x() > below.min().x() && now.x() < below.max().x() && now.y() > below.min().y() &&
                  now.y() < below.max().y())
          << g.name << ": " << o.name << " is not over " << scene.objects[s].name;
    }
  }
  EXPECT_GE(stacked, 5) << "twelve scenes should hold a few stacks";
}

TEST(SceneCheck, ReportsTheKitchenAndNamesWhatDoesNotRest) {
  const SceneCheck c = check_scene(testing::kitchen());
  EXPECT_EQ(c.objects, 20u);
  EXPECT_EQ(c.movable, 16u);
  EXPECT_GT(c.parts, c.colliding_parts);
  EXPECT_FALSE(c.most_moved.empty());
  EXPECT_LT(c.moved, 0.01);
  Scene floating = testing::kitchen();
  floating.objects[static_cast<std::size_t>(floating.find("wooden_cube_1"))].pose.translation().z() += 0.05f;
  EXPECT_NE(message_of([&] { check_scene(floating); }).find("object \"wooden_cube_1\" does not rest"),
            std::string::npos);
}

}  // namespace
}  // namespace affmap::robot::sim
