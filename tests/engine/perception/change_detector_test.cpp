#include "engine/perception/change_detector.h"

#include <cstdio>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/image.h"
#include "engine/perception/cloud_io.h"
#include "engine/perception/supervoxels.h"
#include "tests/engine/perception/real_data.h"
#include "tests/support/error_message.h"

namespace affmap::engine::perception {
namespace {

using affmap::testing::message_of;

using testing::mosd_object;
using testing::real_data;


/// An organised 100 × 100 view of a grey plane at 1 m (2 mm pixels), with
/// a 4 × 4 cm box 5 cm tall whose top is at (cx, cy). noise shifts z.
core::Cloud scene(float cx, float cy, core::Rgb box_colour, float noise_mm = 0) {
  core::Cloud c;
  c.width = c.height = 100;
  for (int v = 0; v < 100; ++v) {
    for (int u = 0; u < 100; ++u) {
      core::Point p;
      p.x = -0.1f + 0.002f * u;
      p.y = -0.1f + 0.002f * v;
      const bool on_box = std::abs(p.x - cx) < 0.02f && std::abs(p.y - cy) < 0.02f;
      // Deterministic ±noise pattern.
      const float jitter = noise_mm * 0.001f * (((u * 7 + v * 13) % 5) - 2) / 2.0f;
      p.z = (on_box ? 0.95f : 1.0f) + jitter;
      const core::Rgb col = on_box ? box_colour : core::Rgb{150, 150, 150};
      p.r = col.r, p.g = col.g, p.b = col.b;
      c.points.push_back(p);
    }
  }
  return c;
}

core::Segment region(const core::Cloud& c, float cx, float cy, float half) {
  core::Segment s;
  for (std::uint32_t i = 0; i < c.size(); ++i) {
    if (std::abs(c.points[i].x - cx) < half && std::abs(c.points[i].y - cy) < half) s.point_indices.push_back(i);
  }
  return s;
}

TEST(ChangeOptions, DefaultsValidateAndBadValuesAreNamed) {
  ChangeOptions o;
  EXPECT_FLOAT_EQ(o.resolution, 0.01f);
  EXPECT_NO_THROW(o.validate());
  o.resolution = 0.5f;
  EXPECT_EQ(message_of([&] { o.validate(); }), "change detector option resolution must be in [0.002, 0.2], got 0.5");
  o = ChangeOptions{};
  o.min_fraction = 0;
  EXPECT_EQ(message_of([&] { o.validate(); }), "change detector option min_fraction must be in (0, 1], got 0");
  o = ChangeOptions{};
  o.colour_distance = 2;
  EXPECT_EQ(message_of([&] { o.validate(); }), "change detector option colour_distance must be in [5, 200], got 2");
  EXPECT_EQ(message_of([] { change_options_from_json({{"res", 1}}); }),
            "unknown change detector option \"res\" (expected resolution, distance, outlier_radius, "
            "min_neighbours, colour_distance, min_fraction)");
  EXPECT_FLOAT_EQ(change_options_from_json({{"min_fraction", 0.5}}).min_fraction, 0.5f);
}

TEST(ChangeDetector, MovedBoxIsChangedAndTheTableIsNot) {
  const core::Cloud before = scene(-0.05f, 0.0f, {200, 30, 30});
  const core::Cloud after = scene(0.05f, 0.0f, {200, 30, 30}, 3.0f);
  const ChangeDetector d;
  const ChangeResult moved = d.detect(before, after, region(before, -0.05f, 0.0f, 0.015f));
  EXPECT_TRUE(moved.changed);
  EXPECT_GT(moved.fraction, 0.95f);
  const ChangeResult table = d.detect(before, after, region(before, 0.0f, 0.07f, 0.02f));
  EXPECT_FALSE(table.changed);
  EXPECT_EQ(table.gone_points, 0u);
}

TEST(ChangeDetector, DepthNoiseAloneChangesNothing) {
  const core::Cloud before = scene(0.0f, 0.0f, {200, 30, 30});
  const core::Cloud after = scene(0.0f, 0.0f, {200, 30, 30}, 4.0f);
  const auto gone = ChangeDetector().gone_points(before, after);
  EXPECT_EQ(std::count(gone.begin(), gone.end(), ChangeDetector::kGone), 0);
}

TEST(ChangeDetector, RecolouredObjectInPlaceIsChangedUnlessTheColourTestIsOff) {
  const core::Cloud before = scene(0.0f, 0.0f, {40, 180, 40});
  const core::Cloud after = scene(0.0f, 0.0f, {200, 30, 30});
  const core::Segment box = region(before, 0.0f, 0.0f, 0.015f);
  EXPECT_TRUE(ChangeDetector().detect(before, after, box).changed);
  ChangeOptions geometric_only;
  geometric_only.colour_distance = 0;
  EXPECT_FALSE(ChangeDetector(geometric_only).detect(before, after, box).changed);
}

TEST(ChangeDetector, OccludedPointsAreNotCounted) {
  // The box moves in front of the table patch we watch.
  const core::Cloud before = scene(0.06f, 0.06f, {200, 30, 30});
  const core::Cloud after = scene(0.0f, 0.0f, {200, 30, 30});
  const ChangeResult r = ChangeDetector().detect(before, after, region(before, 0.0f, 0.0f, 0.01f));
  EXPECT_EQ(r.occluded_points, r.valid_points);
  EXPECT_FALSE(r.changed);
}

TEST(ChangeDetector, TargetOutsideTheCloudIsRejected) {
  const core::Cloud c = scene(0.0f, 0.0f, {200, 30, 30});
  core::Segment s;
  s.id = 7;
  s.point_indices = {20000};
  EXPECT_EQ(message_of([&] { ChangeDetector().detect(c, c, s); }),
            "target segment 7 has point index 20000 outside the before cloud (10000 points)");
}

struct Pair {
  const char* before;
  const char* after;
  std::uint32_t moved;  // mOSD object (label decade) of `before` that moved
};

// Which object moved was read off the images (mOSD renumbers objects between
// frames, so labels cannot be matched across a pair):
//   learn6→7 object 20 (small box to behind the big box), learn9→10 object 20
//   (knocked over), learn11→12 object 30 (green box replaced by a red one),
//   learn14→15 object 40 (small box from behind to the front right).
// Measured at the default options (a supervoxel of the before frame belongs to
// the object of its majority label):
//   pair        moved object changed   table changed
//   learn6→7    14/14                  0/492
//   learn9→10   13/15                  0/480   (the lying box fills part of
//                                               where it stood)
//   learn11→12  9/9                    2/505   (found by colour: the red box
//                                               covers the green one's place)
//   learn14→15  7/7                    0/480
//   all         43/45 = 95.6%          2/1957 = 0.1%
// Without the colour test (colour_distance 0) the moved rate drops to 33/45.
TEST(ChangeDetector, MosdPairsMovedObjectChangedTableNot) {
  AFFMAP_REQUIRE_REAL_DATA();
  const std::vector<Pair> pairs = {{"learn6", "learn7", 20}, {"learn9", "learn10", 20},
                                   {"learn11", "learn12", 30}, {"learn14", "learn15", 40}};
  std::size_t moved = 0, moved_changed = 0, table = 0, table_changed = 0;
  for (const Pair& p : pairs) {
    SCOPED_TRACE(p.before);
    const core::Cloud before = load_cloud(real_data(std::string("mosd/") + p.before + ".pcd"));
    const core::Cloud after = load_cloud(real_data(std::string("mosd/") + p.after + ".pcd"));
    const core::Segmentation s = segment(before, SupervoxelOptions{});
    const std::vector<ChangeResult> results = ChangeDetector().detect_all(before, after, s);
    std::size_t m = 0, mc = 0, t = 0, tc = 0;
    for (const core::Segment& seg : s.segments) {
      std::map<std::uint32_t, std::size_t> counts;
      for (std::uint32_t i : seg.point_indices) ++counts[mosd_object(before.labels[i])];
      const auto best = std::max_element(counts.begin(), counts.end(),
                                         [](auto& a, auto& b) { return a.second < b.second; });
      if (best->first == p.moved) ++m, mc += results[seg.id].changed;
      if (best->first == 1) ++t, tc += results[seg.id].changed;
    }
    std::printf("[ measured ] %s->%s moved %zu/%zu changed, table %zu/%zu changed\n", p.before,
                p.after, mc, m, tc, t);
    EXPECT_GE(mc * 10, m * 8);
    EXPECT_LE(tc * 100, t * 2);
    moved += m, moved_changed += mc, table += t, table_changed += tc;
  }
  EXPECT_GE(static_cast<double>(moved_changed) / moved, 0.9);
  EXPECT_LE(static_cast<double>(table_changed) / table, 0.05);
}

// PCL's grabber_sequences frames: the camera moves slightly, nothing else.
// Measured false changes (supervoxels of the first frame flagged): frames
// 0→1 22/995 = 2.2%, 1→2 43/989 = 4.3% (colour edges of the textured carpet
// and a motion-blurred laptop); the bound is 5%.
TEST(ChangeDetector, GrabberSequenceCameraJitterRaisesFewFalseChanges) {
  AFFMAP_REQUIRE_REAL_DATA();
  const char* frames[] = {"pcl/frame_20121214T142255.814212.pcd", "pcl/frame_20121214T142256.068683.pcd",
                          "pcl/frame_20121214T142256.332395.pcd"};
  for (int k = 0; k + 1 < 3; ++k) {
    const core::Cloud before = load_cloud(real_data(frames[k]));
    const core::Cloud after = load_cloud(real_data(frames[k + 1]));
    const core::Segmentation s = segment(before, SupervoxelOptions{});
    const auto results = ChangeDetector().detect_all(before, after, s);
    const auto changed = std::count_if(results.begin(), results.end(), [](auto& r) { return r.changed; });
    std::printf("[ measured ] grabber frame %d->%d: %ld/%zu supervoxels changed\n", k, k + 1,
                static_cast<long>(changed), results.size());
    EXPECT_LE(static_cast<double>(changed), 0.05 * static_cast<double>(results.size()));
  }
}

}  // namespace
}  // namespace affmap::engine::perception
