// The engine's effect detectors (engine/perception) applied to the
// simulator's observations agree with the simulator's ground truth on a
// sweep of actions, as they must for the simulator to train the learner the
// way a real PR2 would:
//  - change detector (push): "the target changed" vs "the object under the
//    target moved, or another one came to lie there";
//  - screen-colour detector (press): "the status rectangle is green" vs "a
//    cap was activated";
//  - gripper detector (lift): "not fully closed" vs "the target lies on a
//    liftable object".
// The target supervoxel is stood in for by the before-cloud's points within
// 2.5 cm of the target pixel's point (the seed size VCCS would give).

#include <cstdio>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "engine/perception/change_detector.h"
#include "engine/perception/gripper_detector.h"
#include "engine/perception/screen_detector.h"
#include "engine/perception/supervoxels.h"
#include "sim_fixtures.h"

namespace affmap::robot::sim {
namespace {

namespace perception = engine::perception;
using core::Primitive;

constexpr float kSegmentRadius = 0.025f;

const core::Point& at(const core::Cloud& cloud, int u, int v) {
  return cloud.points[static_cast<std::size_t>(v) * cloud.width + u];
}

Eigen::Vector3f xyz(const core::Point& p) { return {p.x, p.y, p.z}; }

/// Surface normal at a pixel from its organised neighbours, facing the camera.
std::optional<Eigen::Vector3f> normal_at(const core::Cloud& cloud, int u, int v) {
  const int k = 3;
  if (u < k || v < k || u + k >= static_cast<int>(cloud.width) || v + k >= static_cast<int>(cloud.height)) {
    return std::nullopt;
  }
  const core::Point &l = at(cloud, u - k, v), &r = at(cloud, u + k, v), &t = at(cloud, u, v - k),
                    &b = at(cloud, u, v + k);
  if (!l.valid() || !r.valid() || !t.valid() || !b.valid()) return std::nullopt;
  Eigen::Vector3f n = (xyz(r) - xyz(l)).cross(xyz(b) - xyz(t));
  if (n.norm() < 1e-9f) return std::nullopt;
  n.normalize();
  if (n.dot(xyz(at(cloud, u, v))) > 0.0f) n = -n;
  return n;
}

/// The target "supervoxel": valid points within kSegmentRadius of the pixel's point.
core::Segment segment_around(const core::Cloud& cloud, int u, int v) {
  core::Segment segment;
  const Eigen::Vector3f centre = xyz(at(cloud, u, v));
  segment.centroid = centre;
  for (int y = std::max(0, v - 30); y < std::min<int>(cloud.height, v + 31); ++y) {
    for (int x = std::max(0, u - 30); x < std::min<int>(cloud.width, u + 31); ++x) {
      const core::Point& p = at(cloud, x, y);
      if (p.valid() && (xyz(p) - centre).norm() <= kSegmentRadius) {
        segment.point_indices.push_back(static_cast<std::uint32_t>(y * cloud.width + x));
      }
    }
  }
  return segment;
}

/// Fraction of the segment's points whose object changed between two frames.
double covered_fraction(const std::vector<int>& before, const std::vector<int>& after, const core::Segment& segment) {
  std::size_t changed = 0;
  for (const auto i : segment.point_indices) changed += before[i] != after[i];
  return segment.point_indices.empty() ? 0.0 : static_cast<double>(changed) / segment.point_indices.size();
}

struct Tally {
  int agree = 0, total = 0, positives = 0;
  double rate() const { return total ? static_cast<double>(agree) / total : 0.0; }
  void add(bool detected, bool truth) {
    ++total;
    agree += detected == truth;
    positives += truth;
  }
};

core::Action camera_action(Primitive primitive, const Eigen::Vector3f& target, const Eigen::Vector3f& normal) {
  core::Action action;
  action.primitive = primitive;
  action.target = target;
  action.normal = normal;
  return action;
}

/// Push targets (world): the top and the robot-facing side of every movable
/// object as the scene starts, and a grid over the bare table.
std::vector<Eigen::Vector3f> push_targets(const Scene& scene) {
  std::vector<Eigen::Vector3f> targets;
  for (const SceneObject& object : scene.objects) {
    if (object.fixed) continue;
    const Eigen::AlignedBox3f box = object.world_box();
    targets.emplace_back(box.center().x(), box.center().y(), box.max().z() - 0.003f);
    targets.emplace_back(box.min().x() + 0.003f, box.center().y(), box.center().z());
  }
  for (float x = 0.45f; x < 0.7f; x += 0.1f) {
    for (float y = -0.5f; y <= 0.5f; y += 0.2f) targets.emplace_back(x, y, 0.72f);
  }
  return targets;
}

TEST(DetectorAgreement, ChangeDetectorAgreesWithWhatMovedOnAPushSweep) {
  SimOptions options;
  options.seed = 3;
  SimRobot robot(testing::kitchen(), options);
  const perception::ChangeDetector detector;
  const Eigen::Isometry3f camera_from_world = robot.world_from_camera().inverse(Eigen::Isometry);
  Tally tally;
  for (const Eigen::Vector3f& world : push_targets(robot.scene())) {
    const core::Observation before = robot.observe();
    const auto pixel = robot.kinect().project(camera_from_world * world);
    if (!pixel) continue;
    const int u = pixel->x(), v = pixel->y();
    const auto normal = normal_at(before.cloud, u, v);
    if (!at(before.cloud, u, v).valid() || !normal) continue;
    const core::Segment target = segment_around(before.cloud, u, v);
    if (target.point_indices.size() < 20) continue;
    const std::vector<int> labels = robot.object_labels(before.cloud);
    const int object = testing::majority(labels, target);
    if (object < 0) continue;
    const std::string name = robot.scene().objects[object].name;
    const core::Outcome outcome =
        robot.execute(camera_action(Primitive::push, xyz(at(before.cloud, u, v)), *normal));
    if (outcome.status != core::OutcomeStatus::executed) continue;
    const auto& moved = robot.last_effect().moved;
    const core::Observation after = robot.observe();
    // Changed: the object under the target moved, or others came to lie on
    // a quarter of it or more (the detector's min_fraction).
    const bool truth = std::find(moved.begin(), moved.end(), name) != moved.end() ||
                       covered_fraction(labels, robot.object_labels(after.cloud), target) >= 0.25;
    const bool detected = detector.detect(before.cloud, after.cloud, target).changed;
    tally.add(detected, truth);
    if (detected != truth) {
      std::printf("push at pixel (%d, %d) on %s: detected %d, moved %d (%s)\n", u, v, name.c_str(), detected, truth,
                  to_string(Primitive::push, robot.last_effect()).c_str());
    }
  }
  std::printf("change detector vs ground truth: %d / %d pushes agree (%.1f %%), %d moved the target\n",
              tally.agree, tally.total, 100.0 * tally.rate(), tally.positives);
  EXPECT_GE(tally.total, 30);
  EXPECT_GE(tally.positives, 10);
  EXPECT_GE(tally.rate(), 0.9);
}

perception::ScreenOptions screen_region(const SimRobot& robot) {
  const SceneObject& screen = testing::object(robot, "screen");
  for (std::size_t i = 0; i < screen.parts.size(); ++i) {
    if (screen.parts[i].role != PartRole::status) continue;
    const Eigen::AlignedBox3f box = screen.part_world_box(i);
    const Eigen::Isometry3f camera_from_world = robot.world_from_camera().inverse(Eigen::Isometry);
    Eigen::AlignedBox2i pixels;
    for (int c = 0; c < 8; ++c) {
      if (auto p = robot.kinect().project(camera_from_world * box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(c)))) {
        pixels.extend(*p);
      }
    }
    const Eigen::Vector2i margin = pixels.sizes() / 5;
    perception::ScreenOptions options;
    options.region = {pixels.min().x() + margin.x(), pixels.min().y() + margin.y(),
                      pixels.sizes().x() - 2 * margin.x(), pixels.sizes().y() - 2 * margin.y()};
    return options;
  }
  throw Error("no status rectangle");
}

TEST(DetectorAgreement, ScreenDetectorAgreesWithTheButtonsOnAPressSweep) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  const perception::ScreenOptions screen = screen_region(robot);
  const SceneObject& panel = testing::object(robot, "button_panel");
  std::vector<Eigen::Vector3f> targets;  // world, all pressed horizontally
  for (std::size_t i = 0; i < panel.parts.size(); ++i) {
    if (panel.parts[i].role != PartRole::cap) continue;
    const Eigen::AlignedBox3f cap = panel.part_world_box(i);
    const Eigen::Vector3f front(cap.min().x(), cap.center().y(), cap.center().z());
    for (const Eigen::Vector3f& offset : {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0, 0.01f, 0.005f),
                                         Eigen::Vector3f(0.012f, 0.03f, 0.0f), Eigen::Vector3f(0.012f, 0.0f, -0.031f)}) {
      targets.push_back(front + offset);  // cap centre, off-centre on the cap, housing ×2
    }
  }
  targets.push_back({0.785f, -0.05f, 0.80f});  // the panel's board
  targets.push_back({0.785f, -0.45f, 0.90f});
  Tally tally;
  for (const Eigen::Vector3f& world : targets) {
    const core::Action action = testing::action_at(robot, Primitive::press, world, -Eigen::Vector3f::UnitX());
    if (robot.execute(action).status != core::OutcomeStatus::executed) continue;
    const core::Observation after = robot.observe();
    const bool green = perception::read_screen(*after.rgb, screen).state == perception::ScreenState::green;
    tally.add(green, robot.last_effect().pressed);
  }
  std::printf("screen detector vs ground truth: %d / %d presses agree, %d activated a cap\n", tally.agree,
              tally.total, tally.positives);
  EXPECT_EQ(tally.total, 22);
  // Caps on springs: a press a little off a cap's centre still drives it past
  // its switch point; the housing's presses do not (9 of the 22 switch: the
  // first cap's two are stopped by the stack of mugs in front of it).
  EXPECT_GE(tally.positives, 8);
  EXPECT_EQ(tally.agree, tally.total);
}

TEST(DetectorAgreement, GripperDetectorAgreesWithLiftabilityOnALiftSweep) {
  SimOptions options;
  options.seed = 5;
  SimRobot robot(testing::kitchen(), options);
  Tally tally;
  for (const char* name : {"wooden_cube_1", "wooden_cube_2", "duplo_green", "duplo_red", "duplo_purple",
                           "duplo_orange", "duplo_yellow", "locomotive_1", "locomotive_2", "bowl_3", "mug_3",
                           "toy_car"}) {
    const Eigen::AlignedBox3f box = testing::object(robot, name).world_box();
    const Eigen::Vector3f top(box.center().x(), box.center().y(), box.max().z());
    const core::Observation before = robot.observe();
    const auto pixel = robot.kinect().project(robot.world_from_camera().inverse(Eigen::Isometry) * top);
    ASSERT_TRUE(pixel) << name;
    const core::Point& p = at(before.cloud, pixel->x(), pixel->y());
    const auto normal = normal_at(before.cloud, pixel->x(), pixel->y());
    if (!p.valid() || !normal) continue;
    const core::Segment target = segment_around(before.cloud, pixel->x(), pixel->y());
    const std::vector<std::uint8_t> liftable = robot.ground_truth("lift", before.cloud);
    std::size_t votes = 0;
    for (const auto i : target.point_indices) votes += liftable[i];
    const bool truth = 2 * votes > target.point_indices.size();
    const core::Outcome outcome = robot.execute(camera_action(Primitive::lift, xyz(p), *normal));
    if (outcome.status != core::OutcomeStatus::executed) continue;
    tally.add(perception::lifted(*robot.observe().gripper_opening, outcome.shortfall), truth);
  }
  std::printf("gripper detector vs ground truth: %d / %d lifts agree, %d on liftable objects\n", tally.agree,
              tally.total, tally.positives);
  EXPECT_GE(tally.total, 10);
  EXPECT_GE(tally.rate(), 0.9);
}

TEST(DetectorAgreement, FrameNoiseMakesVccsSegmentAStaticSceneDifferently) {
  SimRobot robot(testing::kitchen(), SimOptions{});
  const perception::SupervoxelOptions options;
  const core::Cloud first = robot.observe().cloud;
  const core::Cloud second = robot.observe().cloud;
  const core::Segmentation a = perception::segment(first, options);
  const core::Segmentation b = perception::segment(second, options);
  const auto ids_a = perception::point_segment_ids(a, first.size());
  const auto ids_b = perception::point_segment_ids(b, second.size());
  // Pairs of neighbouring pixels grouped together in one frame and apart in
  // the other: the segment boundaries move.
  std::size_t pairs = 0, split = 0;
  for (std::size_t i = 0; i + 1 < first.size(); i += 3) {
    if (ids_a[i] < 0 || ids_a[i + 1] < 0 || ids_b[i] < 0 || ids_b[i + 1] < 0) continue;
    ++pairs;
    split += (ids_a[i] == ids_a[i + 1]) != (ids_b[i] == ids_b[i + 1]);
  }
  std::printf("VCCS on two frames of the static kitchen: %zu and %zu supervoxels, %.2f %% of "
              "neighbour pairs grouped differently\n",
              a.segments.size(), b.segments.size(), 100.0 * split / pairs);
  EXPECT_GT(a.segments.size(), 100u);
  EXPECT_GT(split, pairs / 100);  // the boundaries move...
  const double ratio = static_cast<double>(a.segments.size()) / static_cast<double>(b.segments.size());
  EXPECT_NEAR(ratio, 1.0, 0.1);   // ...over a scene of the same make-up
  // The same frame again (same seed and frame index) segments identically.
  SimRobot replay(testing::kitchen(), SimOptions{});
  const core::Segmentation again = perception::segment(replay.observe().cloud, options);
  EXPECT_EQ(perception::point_segment_ids(again, first.size()), ids_a);
}

}  // namespace
}  // namespace affmap::robot::sim
