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
            "min_neighbours, colour_distance, min_fraction, surface_colour_distance)");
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

/// The same plane with a 10 cm square top (half `half`) 5 cm above it,
/// centred at x = cx, cut into 2 × 2 cm cells: segment id = row * 10 + column,
/// adjacent to its 4 neighbours, normals facing the camera.
core::Cloud flat_top(float cx, float half, core::Rgb colour) {
  core::Cloud c;
  c.width = c.height = 100;
  for (int v = 0; v < 100; ++v) {
    for (int u = 0; u < 100; ++u) {
      core::Point p;
      p.x = -0.1f + 0.002f * u + 0.001f;
      p.y = -0.1f + 0.002f * v + 0.001f;
      const bool on_top = std::abs(p.x - cx) < half && std::abs(p.y) < half;
      p.z = on_top ? 0.95f : 1.0f;
      const core::Rgb col = on_top ? colour : core::Rgb{150, 150, 150};
      p.r = col.r, p.g = col.g, p.b = col.b;
      c.points.push_back(p);
    }
  }
  return c;
}

core::Segmentation cells(const core::Cloud& c) {
  core::Segmentation s;
  s.segments.resize(100);
  s.adjacency.resize(100);
  for (std::uint32_t i = 0; i < c.size(); ++i) {
    const int column = std::min(9, static_cast<int>((c.points[i].x + 0.1f) / 0.02f));
    const int row = std::min(9, static_cast<int>((c.points[i].y + 0.1f) / 0.02f));
    s.segments[static_cast<std::size_t>(row * 10 + column)].point_indices.push_back(i);
  }
  for (std::uint32_t id = 0; id < 100; ++id) {
    core::Segment& seg = s.segments[id];
    seg.id = id;
    seg.normal = Eigen::Vector3f(0, 0, -1);
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (const std::uint32_t i : seg.point_indices) sum += Eigen::Vector3f(c.points[i].x, c.points[i].y, c.points[i].z);
    seg.centroid = sum / static_cast<float>(seg.point_indices.size());
    const int row = static_cast<int>(id / 10), column = static_cast<int>(id % 10);
    if (row > 0) s.adjacency[id].push_back(id - 10);
    if (column > 0) s.adjacency[id].push_back(id - 1);
    if (column < 9) s.adjacency[id].push_back(id + 1);
    if (row < 9) s.adjacency[id].push_back(id + 10);
  }
  return s;
}

TEST(ChangeDetector, AFlatTopMovedInItsOwnPlaneChangesAtItsEdgeWhenTheSurfaceCounts) {
  // A 10 cm top slid 3 cm to the right: the cell pushed (x in [-4, -2] cm)
  // still sees the top; the cell behind it (x in [-6, -4] cm) sees the plane.
  const core::Cloud before = flat_top(-0.02f, 0.05f, {110, 170, 210});
  const core::Cloud after = flat_top(0.01f, 0.05f, {110, 170, 210});
  const core::Segmentation segmentation = cells(before);
  const std::uint32_t target = 5 * 10 + 3, behind = 5 * 10 + 2;
  const ChangeDetector alone;
  EXPECT_FALSE(alone.detect(before, after, segmentation.segments[target]).changed);
  EXPECT_TRUE(alone.detect(before, after, segmentation.segments[behind]).changed);
  EXPECT_FALSE(alone.detect_on_surface(before, after, segmentation, target).changed);  // off by default

  ChangeOptions options;
  options.surface_colour_distance = 10;
  const ChangeDetector with_surface(options);
  // Its surface: the top's cells around it, not the plane's.
  EXPECT_EQ(with_surface.same_surface(before, segmentation, target),
            (std::vector<std::uint32_t>{4 * 10 + 3, 5 * 10 + 2, 5 * 10 + 4, 6 * 10 + 3}));
  const ChangeResult r = with_surface.detect_on_surface(before, after, segmentation, target);
  EXPECT_TRUE(r.changed);
  EXPECT_EQ(r.surface_neighbour, static_cast<int>(behind));
  EXPECT_EQ(r.gone_points, 0u);  // the counts stay the target's own

  // A plane cell beside the top's trailing edge, which changed: that cell
  // lies 2.5 cm nearer on average and in another colour, so the top's
  // motion is not the plane's change.
  const std::uint32_t plane = 5 * 10 + 0;
  EXPECT_EQ(with_surface.same_surface(before, segmentation, plane), (std::vector<std::uint32_t>{4 * 10, 6 * 10}));
  EXPECT_TRUE(alone.detect(before, after, segmentation.segments[5 * 10 + 1]).changed);
  EXPECT_FALSE(with_surface.detect_on_surface(before, after, segmentation, plane).changed);
}

TEST(ChangeOptions, TheSurfaceOptionIsReadAndChecked) {
  EXPECT_FLOAT_EQ(change_options_from_json({{"surface_colour_distance", 12}}).surface_colour_distance, 12.0f);
  EXPECT_EQ(message_of([] { change_options_from_json({{"surface_colour_distance", 0.5}}); }),
            "change detector option surface_colour_distance must be in [1, 100], got 0.5");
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
  std::size_t moved = 0, moved_changed = 0, table = 0, table_changed = 0, table_surface = 0;
  for (const Pair& p : pairs) {
    SCOPED_TRACE(p.before);
    const core::Cloud before = load_cloud(real_data(std::string("mosd/") + p.before + ".pcd"));
    const core::Cloud after = load_cloud(real_data(std::string("mosd/") + p.after + ".pcd"));
    const core::Segmentation s = segment(before, SupervoxelOptions{});
    const std::vector<ChangeResult> results = ChangeDetector().detect_all(before, after, s);
    // With the target's surface counted too (the push preset's choice on the
    // simulator): the table must not change more for it.
    ChangeOptions surface_options;
    surface_options.surface_colour_distance = 10;
    const ChangeDetector with_surface(surface_options);
    const std::vector<std::uint8_t> gone = with_surface.gone_points(before, after);
    std::size_t m = 0, mc = 0, t = 0, tc = 0, mcs = 0, tcs = 0;
    for (const core::Segment& seg : s.segments) {
      std::map<std::uint32_t, std::size_t> counts;
      for (std::uint32_t i : seg.point_indices) ++counts[mosd_object(before.labels[i])];
      const auto best = std::max_element(counts.begin(), counts.end(),
                                         [](auto& a, auto& b) { return a.second < b.second; });
      if (best->first != p.moved && best->first != 1) continue;
      const bool surface_changed = with_surface.decide_on_surface(before, gone, s, seg.id).changed;
      if (best->first == p.moved) ++m, mc += results[seg.id].changed, mcs += surface_changed;
      if (best->first == 1) ++t, tc += results[seg.id].changed, tcs += surface_changed;
    }
    std::printf("[ measured ] %s->%s moved %zu/%zu changed, table %zu/%zu changed; with the surface: "
                "moved %zu, table %zu\n", p.before, p.after, mc, m, tc, t, mcs, tcs);
    EXPECT_GE(mc * 10, m * 8);
    EXPECT_LE(tc * 100, t * 2);
    EXPECT_GE(mcs, mc);
    moved += m, moved_changed += mc, table += t, table_changed += tc, table_surface += tcs;
  }
  EXPECT_GE(static_cast<double>(moved_changed) / moved, 0.9);
  EXPECT_LE(static_cast<double>(table_changed) / table, 0.05);
  EXPECT_LE(static_cast<double>(table_surface) / table, 0.05);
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
