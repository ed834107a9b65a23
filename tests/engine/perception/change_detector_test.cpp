#include "engine/perception/change_detector.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/image.h"
#include "engine/perception/cloud_io.h"
#include "engine/perception/supervoxels.h"
#include "engine/perception/workspace.h"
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
            "min_neighbours, colour_distance, min_fraction, new_surface_distance, surface_colour_distance, surface_radius, segment_colour_distance)");
  o = ChangeOptions{};
  o.new_surface_distance = 0.01f;
  EXPECT_EQ(message_of([&] { o.validate(); }),
            "change detector option new_surface_distance must be in [0.015, 0.5], got 0.01");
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

TEST(ChangeDetector, ATargetHiddenByANewSurfaceChanged) {
  // The box moves in front of the table patch we watch: every one of its
  // pixels now sees a surface that was not there.
  const core::Cloud before = scene(0.06f, 0.06f, {200, 30, 30});
  const core::Cloud after = scene(0.0f, 0.0f, {200, 30, 30});
  const ChangeResult r = ChangeDetector().detect(before, after, region(before, 0.0f, 0.0f, 0.01f));
  EXPECT_TRUE(r.decided);
  EXPECT_TRUE(r.changed);
  EXPECT_EQ(r.covered_points, r.valid_points);
  EXPECT_EQ(r.gone_points + r.occluded_points + r.unseen_points, 0u);
  EXPECT_FLOAT_EQ(r.fraction, 1.0f);
}

TEST(ChangeDetector, ATargetHiddenBySomethingThatWasAlreadyThereIsUndecided) {
  // The box shifts 1 cm (under the change distance) over the table strip
  // beside it: that surface was there, so the strip is occluded, and with
  // nothing of it left in view there is no evidence either way.
  const core::Cloud before = scene(0.0f, 0.0f, {200, 30, 30});
  const core::Cloud after = scene(0.01f, 0.0f, {200, 30, 30});
  core::Segment strip;
  for (std::uint32_t i = 0; i < before.size(); ++i) {
    const core::Point& p = before.points[i];
    if (p.x > 0.0205f && p.x < 0.0295f && std::abs(p.y) < 0.015f) strip.point_indices.push_back(i);
  }
  ASSERT_GT(strip.point_indices.size(), 20u);
  const ChangeResult r = ChangeDetector().detect(before, after, strip);
  EXPECT_EQ(r.occluded_points, r.valid_points);
  EXPECT_FALSE(r.decided);
  EXPECT_FALSE(r.changed);
  // The box itself, shifted less than the change distance, did not change.
  const ChangeResult box = ChangeDetector().detect(before, after, region(before, 0.0f, 0.0f, 0.015f));
  EXPECT_TRUE(box.decided);
  EXPECT_FALSE(box.changed);
}

TEST(ChangeDetector, ATargetWithoutDepthAfterIsUndecided) {
  const core::Cloud before = scene(0.0f, 0.0f, {200, 30, 30});
  core::Cloud after = before;
  const core::Segment box = region(before, 0.0f, 0.0f, 0.015f);
  for (std::uint32_t i : region(before, 0.0f, 0.0f, 0.025f).point_indices) after.points[i].x = NAN;
  const ChangeResult r = ChangeDetector().detect(before, after, box);
  EXPECT_EQ(r.unseen_points, r.valid_points);
  EXPECT_FALSE(r.decided);
  EXPECT_FALSE(r.changed);
  // Without a shared camera grid nothing says where the camera looked: the
  // points without an after point near them are gone.
  core::Cloud before_flat = before, after_flat = after;
  before_flat.height = after_flat.height = 1;
  before_flat.width = after_flat.width = static_cast<std::uint32_t>(before.size());
  const ChangeResult flat = ChangeDetector().detect(before_flat, after_flat, box);
  EXPECT_TRUE(flat.decided);
  EXPECT_TRUE(flat.changed);
  EXPECT_EQ(flat.gone_points, flat.valid_points);
}

TEST(ChangeDetector, AStaticSceneIsDecidedUnchanged) {
  const core::Cloud before = scene(0.0f, 0.0f, {200, 30, 30});
  const core::Cloud after = scene(0.0f, 0.0f, {200, 30, 30}, 4.0f);
  for (const float x : {0.0f, 0.06f}) {
    const ChangeResult r = ChangeDetector().detect(before, after, region(before, x, 0.0f, 0.015f));
    EXPECT_TRUE(r.decided);
    EXPECT_FALSE(r.changed);
    EXPECT_EQ(r.evidence(), r.valid_points);
    EXPECT_EQ(r.gone_points + r.covered_points, 0u);
  }
  core::Segment none;
  none.point_indices = {0};
  core::Cloud hole = before;
  hole.points[0].z = NAN;
  EXPECT_FALSE(ChangeDetector().detect(hole, after, none).decided) << "no valid point before: undecided";
}

TEST(ChangeDetector, CropAfterKeepsWhatLiesBeyondTheBoxButNotWhatIsInFrontOfIt) {
  // Only the box's top (z 0.95 m) is inside the workspace; the table (1 m) is beyond it.
  WorkspaceBox box;
  box.min.z() = 0.9f;
  box.max.z() = 0.97f;
  const core::Cloud before = crop(scene(0.0f, 0.0f, {200, 30, 30}), box);
  const core::Segment top = region(before, 0.0f, 0.0f, 0.015f);
  const ChangeDetector d;
  // Pushed away: where the box stood the table shows, beyond the box.
  const core::Cloud away = scene(0.09f, 0.09f, {200, 30, 30});
  EXPECT_FALSE(d.detect(before, crop(away, box), top).decided) << "cropped like the before cloud, it is unseen";
  const ChangeResult pushed = d.detect(before, d.crop_after(away, before, box), top);
  EXPECT_TRUE(pushed.decided);
  EXPECT_TRUE(pushed.changed);
  // Something in front of the box, nearer than the workspace (an arm above
  // the table): no evidence.
  core::Cloud arm = scene(0.0f, 0.0f, {200, 30, 30});
  for (std::uint32_t i : region(arm, 0.0f, 0.0f, 0.03f).point_indices) arm.points[i].z = 0.5f;
  EXPECT_FALSE(d.detect(before, d.crop_after(arm, before, box), top).decided);
  EXPECT_FALSE(d.crop_after(arm, before, box).points[top.point_indices[0]].valid());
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

TEST(ChangeDetector, WithARadiusTheSurfaceReachesTheTopsFarEdge) {
  // The same top slid 3 cm, pushed at its cell x in [0, 2] cm: the cells
  // around that one all still see the top; the one that changed (x in
  // [-6, -4] cm) is three cells away.
  const core::Cloud before = flat_top(-0.02f, 0.05f, {110, 170, 210});
  const core::Cloud after = flat_top(0.01f, 0.05f, {110, 170, 210});
  const core::Segmentation segmentation = cells(before);
  const std::uint32_t target = 5 * 10 + 5;
  ChangeOptions options;
  options.surface_colour_distance = 10;
  const ChangeDetector adjacent(options);
  // Three of its four neighbours: the cell x in [2, 4] cm is half plane.
  EXPECT_EQ(adjacent.same_surface(before, segmentation, target).size(), 3u);
  EXPECT_FALSE(adjacent.detect_on_surface(before, after, segmentation, target).changed);
  options.surface_radius = 0.08f;
  const ChangeDetector within(options);
  const std::vector<std::uint32_t> surface = within.same_surface(before, segmentation, target);
  // The top's cells within 8 cm, and none of the plane's.
  for (const std::uint32_t j : surface) {
    EXPECT_LT(segmentation.segments[j].centroid.z(), 0.96f) << j;
    EXPECT_LE((segmentation.segments[j].centroid - segmentation.segments[target].centroid).norm(), 0.08f) << j;
  }
  EXPECT_NE(std::find(surface.begin(), surface.end(), 5 * 10 + 2), surface.end());
  const ChangeResult r = within.detect_on_surface(before, after, segmentation, target);
  EXPECT_TRUE(r.changed);
  EXPECT_GE(r.surface_neighbour, 0);
  EXPECT_LT(segmentation.segments[static_cast<std::size_t>(r.surface_neighbour)].centroid.x(), -0.04f);
}

/// The plane with a 6 × 6 cm disc-like patch 5 mm thick at x = cx, of a
/// colour ~17 ΔE from the plane's, with a ±4 level speckle on both.
core::Cloud thin_patch(float cx) {
  core::Cloud c;
  c.width = c.height = 100;
  for (int v = 0; v < 100; ++v) {
    for (int u = 0; u < 100; ++u) {
      core::Point p;
      p.x = -0.1f + 0.002f * u + 0.001f;
      p.y = -0.1f + 0.002f * v + 0.001f;
      const bool on = std::abs(p.x - cx) < 0.03f && std::abs(p.y) < 0.03f;
      p.z = on ? 0.995f : 1.0f;
      const int speckle = ((u * 7 + v * 13) % 9) - 4;
      const core::Rgb col = on ? core::Rgb{168, 152, 122} : core::Rgb{150, 150, 150};
      p.r = static_cast<std::uint8_t>(col.r + speckle);
      p.g = static_cast<std::uint8_t>(col.g + speckle);
      p.b = static_cast<std::uint8_t>(col.b + speckle);
      c.points.push_back(p);
    }
  }
  return c;
}

TEST(ChangeDetector, AThinThingOfTheTablesHueSlidOffIsSeenByItsMeanColour) {
  const core::Cloud before = thin_patch(-0.04f), after = thin_patch(0.05f);
  const core::Segment target = region(before, -0.04f, 0.0f, 0.025f);
  // Point by point, the plane 5 mm below is near and within ΔE 30.
  const ChangeResult point_wise = ChangeDetector().detect(before, after, target);
  EXPECT_TRUE(point_wise.decided);
  EXPECT_FALSE(point_wise.changed);
  ChangeOptions options;
  options.segment_colour_distance = 10;
  const ChangeDetector mean_colour(options);
  const ChangeResult r = mean_colour.detect(before, after, target);
  EXPECT_TRUE(r.changed);
  EXPECT_TRUE(r.recoloured);
  EXPECT_GT(r.colour_shift, 10.0f);
  // Nothing moved: the speckle averages out.
  const ChangeResult still = mean_colour.detect(before, thin_patch(-0.04f), target);
  EXPECT_FALSE(still.changed);
  EXPECT_LT(still.colour_shift, 1.0f);
}

TEST(ChangeOptions, TheSurfaceOptionIsReadAndChecked) {
  EXPECT_FLOAT_EQ(change_options_from_json({{"surface_colour_distance", 12}}).surface_colour_distance, 12.0f);
  EXPECT_EQ(message_of([] { change_options_from_json({{"surface_colour_distance", 0.5}}); }),
            "change detector option surface_colour_distance must be in [1, 100], got 0.5");
  EXPECT_FLOAT_EQ(change_options_from_json({{"surface_radius", 0.15}}).surface_radius, 0.15f);
  EXPECT_EQ(message_of([] { change_options_from_json({{"surface_radius", -0.1}}); }),
            "change detector option surface_radius must be in [0, 1], got -0.1");
  EXPECT_FLOAT_EQ(change_options_from_json({{"segment_colour_distance", 10}}).segment_colour_distance, 10.0f);
  EXPECT_EQ(message_of([] { change_options_from_json({{"segment_colour_distance", 1}}); }),
            "change detector option segment_colour_distance must be in [2, 100], got 1");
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

/// A supervoxel of a before frame as the labels see it: its object (the
/// majority label's) and whether an object stands in front of it after (at
/// least a quarter of its points' pixels labelled with an object in the
/// after frame: the table where the moved object came to lie).
struct Truth {
  std::uint32_t object = 0;
  bool covered_after = false;
};

Truth truth_of(const core::Segment& seg, const core::Cloud& before, const core::Cloud& after) {
  std::map<std::uint32_t, std::size_t> counts;
  std::size_t valid = 0, covered = 0;
  for (std::uint32_t i : seg.point_indices) {
    ++counts[mosd_object(before.labels[i])];
    if (!before.points[i].valid()) continue;
    ++valid;
    covered += mosd_object(after.labels[i]) >= 20;
  }
  const auto best = std::max_element(counts.begin(), counts.end(), [](auto& a, auto& b) { return a.second < b.second; });
  return {best->first, covered * 4 >= valid};
}

struct Tally {
  std::size_t moved = 0, moved_changed = 0, table = 0, table_changed = 0, table_covered = 0,
              table_changed_covered = 0, undecided = 0;
  /// Table supervoxels changed though nothing came in front of them.
  std::size_t table_false() const { return table_changed - table_changed_covered; }
};

/// Tally of the moved object's and the table's supervoxels of one pair.
Tally tally(const Pair& p, const core::Cloud& before, const core::Cloud& after, const core::Segmentation& s,
            const std::vector<ChangeResult>& results) {
  Tally t;
  for (const core::Segment& seg : s.segments) {
    const Truth truth = truth_of(seg, before, after);
    const ChangeResult& r = results[seg.id];
    if (truth.object == p.moved) ++t.moved, t.moved_changed += r.changed;
    if (truth.object != 1) continue;
    ++t.table;
    t.table_changed += r.changed;
    t.table_covered += truth.covered_after;
    t.table_changed_covered += r.changed && truth.covered_after;
    t.undecided += !r.decided;
  }
  return t;
}

// Which object moved was read off the images (mOSD renumbers objects between
// frames, so labels cannot be matched across a pair):
//   learn6→7 object 20 (small box to behind the big box), learn9→10 object 20
//   (knocked over), learn11→12 object 30 (green box replaced by a red one),
//   learn14→15 object 40 (small box from behind to the front right).
// Measured at the default options (a supervoxel of the before frame belongs to
// the object of its majority label; "covered": an object stands in front of
// at least a quarter of its points after):
//   pair        moved object changed   table changed (covered by an object after / not)
//   learn6→7    14/14                  15/492 (15 / 0; 15 covered in all)
//   learn9→10   13/15                  10/480 (10 / 0; 12)   the lying box fills
//                                                            part of where it stood
//   learn11→12  9/9                    19/505 (19 / 0; 22)
//   learn14→15  7/7                    6/480  (6 / 0; 7)
//   all         43/45 = 95.6%          50/1957 = 2.6%, every one of them covered by the
//                                      moved object after; none changed elsewhere
// With the target's surface counted (ΔE 10): the same 43/45 and 50/1957, none
// elsewhere. Before covered points counted, the table's figure was 2/1957
// (both covered by the red box) and 7/1957 with the surface. With the surface
// within 15 cm and the target's mean colour (ΔE 10) too: see the printout;
// the mean colour with lightness counted fully flagged 10 table supervoxels
// that nothing covered (the moved boxes' shadows), 3 with it halved.
// Without the colour test (colour_distance 0) the moved rate drops.
TEST(ChangeDetector, MosdPairsMovedObjectChangedTableNot) {
  AFFMAP_REQUIRE_REAL_DATA();
  const std::vector<Pair> pairs = {{"learn6", "learn7", 20}, {"learn9", "learn10", 20},
                                   {"learn11", "learn12", 30}, {"learn14", "learn15", 40}};
  Tally all, all_surface;
  for (const Pair& p : pairs) {
    SCOPED_TRACE(p.before);
    const core::Cloud before = load_cloud(real_data(std::string("mosd/") + p.before + ".pcd"));
    const core::Cloud after = load_cloud(real_data(std::string("mosd/") + p.after + ".pcd"));
    const core::Segmentation s = segment(before, SupervoxelOptions{});
    const Tally t = tally(p, before, after, s, ChangeDetector().detect_all(before, after, s));
    // With the push preset's additions for the simulator's scenes (the
    // target's surface counted, within 15 cm, and its mean colour): the
    // table must not change more for them.
    ChangeOptions surface_options;
    surface_options.surface_colour_distance = 10;
    surface_options.surface_radius = 0.15f;
    surface_options.segment_colour_distance = 10;
    const ChangeDetector with_surface(surface_options);
    const std::vector<ChangeResult> surface_results = with_surface.detect_all_on_surface(before, after, s);
    const Tally ts = tally(p, before, after, s, surface_results);
    std::printf("[ measured ] %s->%s moved %zu/%zu changed, table %zu/%zu changed (%zu covered by an object "
                "after, %zu not; %zu covered in all; %zu undecided); with the surface: moved %zu, table %zu "
                "(%zu not covered)\n",
                p.before, p.after, t.moved_changed, t.moved, t.table_changed, t.table, t.table_changed_covered,
                t.table_false(), t.table_covered, t.undecided, ts.moved_changed, ts.table_changed, ts.table_false());
    EXPECT_GE(t.moved_changed * 10, t.moved * 8);
    EXPECT_LE(t.table_false() * 100, t.table);
    EXPECT_LE(ts.table_false() * 100, t.table);
    EXPECT_GE(ts.moved_changed, t.moved_changed);
    for (Tally* sum : {&all, &all_surface}) {
      const Tally& x = sum == &all ? t : ts;
      sum->moved += x.moved, sum->moved_changed += x.moved_changed, sum->table += x.table;
      sum->table_changed += x.table_changed, sum->table_changed_covered += x.table_changed_covered;
      sum->table_covered += x.table_covered;
    }
  }
  std::printf("[ measured ] all pairs: moved %zu/%zu changed, table %zu/%zu changed of which %zu not covered; "
              "with the surface %zu/%zu, %zu not covered\n",
              all.moved_changed, all.moved, all.table_changed, all.table, all.table_false(),
              all_surface.table_changed, all_surface.table, all_surface.table_false());
  EXPECT_GE(static_cast<double>(all.moved_changed) / static_cast<double>(all.moved), 0.9);
  EXPECT_LE(static_cast<double>(all.table_false()) / static_cast<double>(all.table), 0.01);
  EXPECT_LE(static_cast<double>(all_surface.table_false()) / static_cast<double>(all.table), 0.01);
  // The table supervoxels the moved objects came to cover are, most of them, seen changed.
  EXPECT_GE(all.table_changed_covered * 10, all.table_covered * 8);
}

// The small box knocked over (learn9 → learn10: standing → lying) and the
// reverse (learn10 → learn9: lying → standing up, toward the camera). Per
// supervoxel of the box, measured at the defaults:
//   learn9→10 (standing box, 15 supervoxels): 13 changed; the two that are
//     not are the box's foot, which the lying box still fills;
//   learn10→9 (lying box, 15 supervoxels): 15 changed — where the box stood
//     up, its new front face covers what was its top;
// table: 10/480 and 1/476 changed, every one covered by the box after.
TEST(ChangeDetector, MosdBoxKnockedOverAndStoodUpAgainIsSeenBothWays) {
  AFFMAP_REQUIRE_REAL_DATA();
  for (const Pair& p : {Pair{"learn9", "learn10", 20}, Pair{"learn10", "learn9", 20}}) {
    SCOPED_TRACE(p.before);
    const core::Cloud before = load_cloud(real_data(std::string("mosd/") + p.before + ".pcd"));
    const core::Cloud after = load_cloud(real_data(std::string("mosd/") + p.after + ".pcd"));
    const core::Segmentation s = segment(before, SupervoxelOptions{});
    const std::vector<ChangeResult> results = ChangeDetector().detect_all(before, after, s);
    for (const core::Segment& seg : s.segments) {
      if (truth_of(seg, before, after).object != p.moved) continue;
      const ChangeResult& r = results[seg.id];
      std::printf("[ measured ] %s->%s box supervoxel %u: %zu points, %zu gone, %zu covered, %zu occluded, "
                  "%zu unseen: %.0f%% %s\n",
                  p.before, p.after, seg.id, r.valid_points, r.gone_points, r.covered_points, r.occluded_points,
                  r.unseen_points, 100.0 * r.fraction, !r.decided ? "undecided" : r.changed ? "changed" : "unchanged");
    }
    const Tally t = tally(p, before, after, s, results);
    std::printf("[ measured ] %s->%s box %zu/%zu changed; table %zu/%zu changed, %zu of them covered by an "
                "object after, %zu undecided\n",
                p.before, p.after, t.moved_changed, t.moved, t.table_changed, t.table, t.table_changed_covered,
                t.undecided);
    EXPECT_GE(t.moved_changed * 10, t.moved * 8);
    EXPECT_EQ(t.table_false(), 0u);
  }
}

// PCL's grabber_sequences frames: the camera moves slightly, nothing else.
// Measured false changes (supervoxels of the first frame flagged): frames
// 0→1 20/995 = 2.0%, 1→2 28/989 = 2.8% (colour edges of the textured carpet
// and a motion-blurred laptop; 22 and 43 before points without depth after
// stopped counting as gone); the bound is 5%. The camera's motion shifts
// surfaces 1.5–3 cm and, on a wall seen at a grazing angle, a pixel's depth
// by 3–10 cm: new_surface_distance (3 cm) keeps those from counting as
// covered (at 1.5 cm, 82 and 268 supervoxels changed).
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
