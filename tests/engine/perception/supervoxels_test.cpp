#include "engine/perception/supervoxels.h"

#include <cstdio>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/perception/cloud_io.h"
#include "tests/engine/perception/real_data.h"
#include "tests/engine/perception/segmentation_quality.h"
#include "tests/support/error_message.h"

namespace affmap::engine::perception {
namespace {

using affmap::testing::message_of;

using testing::mosd_object;
using testing::real_data;


/// Two flat 20 × 20 cm patches, red and blue, side by side at 1 m, 2 mm apart.
core::Cloud two_patches() {
  core::Cloud c;
  for (int i = 0; i < 200; ++i) {
    for (int j = 0; j < 100; ++j) {
      core::Point p;
      p.x = -0.2f + 0.002f * i;
      p.y = -0.1f + 0.002f * j;
      p.z = 1.0f;
      const bool left = i < 100;
      p.r = left ? 220 : 20;
      p.b = left ? 20 : 220;
      p.g = 30;
      c.points.push_back(p);
    }
  }
  c.width = static_cast<std::uint32_t>(c.points.size());
  return c;
}

TEST(SupervoxelOptions, DefaultsAreDesignsAndValidate) {
  const SupervoxelOptions o;
  EXPECT_FLOAT_EQ(o.voxel_resolution, 0.008f);
  EXPECT_FLOAT_EQ(o.seed_resolution, 0.05f);
  EXPECT_FLOAT_EQ(o.colour_importance, 0.2f);
  EXPECT_FLOAT_EQ(o.spatial_importance, 0.4f);
  EXPECT_FLOAT_EQ(o.normal_importance, 0.4f);
  EXPECT_EQ(o.min_voxels, 6u);
  EXPECT_NO_THROW(o.validate());
}

TEST(SupervoxelOptions, BadValuesAreNamed) {
  SupervoxelOptions o;
  o.voxel_resolution = 0;
  EXPECT_EQ(message_of([&] { o.validate(); }),
            "supervoxel option voxel_resolution must be in [0.001, 0.1], got 0");
  o = SupervoxelOptions{};
  o.seed_resolution = 0.01f;
  EXPECT_EQ(message_of([&] { o.validate(); }),
            "supervoxel option seed_resolution must be in [0.016, 1], got 0.01");
  o = SupervoxelOptions{};
  o.colour_importance = o.spatial_importance = o.normal_importance = 0;
  EXPECT_EQ(message_of([&] { o.validate(); }),
            "supervoxel options colour_importance, spatial_importance and normal_importance "
            "cannot all be 0");
  o = SupervoxelOptions{};
  o.min_voxels = 0;
  EXPECT_EQ(message_of([&] { o.validate(); }), "supervoxel option min_voxels must be in [1, 100000], got 0");
}

TEST(SupervoxelOptions, JsonRoundTripAndUnknownKey) {
  SupervoxelOptions o;
  o.seed_resolution = 0.1f;
  o.min_voxels = 12;
  o.single_camera_transform = true;
  const SupervoxelOptions back = supervoxel_options_from_json(to_json(o));
  EXPECT_FLOAT_EQ(back.seed_resolution, 0.1f);
  EXPECT_EQ(back.min_voxels, 12u);
  EXPECT_TRUE(back.single_camera_transform);
  EXPECT_EQ(message_of([] { supervoxel_options_from_json({{"seed", 0.1}}); }),
            "unknown supervoxel option \"seed\" (expected voxel_resolution, seed_resolution, "
            "colour_importance, spatial_importance, normal_importance, min_voxels, "
            "single_camera_transform)");
  EXPECT_EQ(message_of([] { supervoxel_options_from_json({{"voxel_resolution", 2.0}}); }),
            "supervoxel option voxel_resolution must be in [0.001, 0.1], got 2");
}

TEST(Supervoxels, SyntheticPatchesAreSplitAtTheColourEdgeWithAConsistentGraph) {
  const core::Cloud c = two_patches();
  const core::Segmentation s = segment(c, SupervoxelOptions{});
  ASSERT_GE(s.segments.size(), 4u);
  ASSERT_EQ(s.adjacency.size(), s.segments.size());
  ASSERT_EQ(s.voxel_normals.size(), s.voxels.size());
  std::size_t covered = 0;
  for (const core::Segment& seg : s.segments) {
    EXPECT_EQ(seg.id, &seg - s.segments.data());
    EXPECT_GE(seg.voxel_indices.size(), 6u);
    EXPECT_NEAR(seg.normal.norm(), 1.0f, 1e-4f);
    EXPECT_LT(seg.normal.z(), -0.95f) << "the normal of a plane facing the camera";
    EXPECT_TRUE(std::is_sorted(seg.point_indices.begin(), seg.point_indices.end()));
    std::size_t left = 0;
    for (std::uint32_t i : seg.point_indices) left += c.points[i].r > 100;
    // Each supervoxel keeps to one colour, up to the voxels straddling the edge.
    EXPECT_TRUE(left <= seg.point_indices.size() / 10 || left >= seg.point_indices.size() * 9 / 10)
        << "segment " << seg.id << ": " << left << " red of " << seg.point_indices.size();
    covered += seg.point_indices.size();
    for (std::uint32_t j : s.adjacency[seg.id]) {
      EXPECT_NE(j, seg.id);
      const auto& back = s.adjacency[j];
      EXPECT_TRUE(std::binary_search(back.begin(), back.end(), seg.id)) << "adjacency is symmetric";
    }
  }
  EXPECT_GT(covered, c.size() * 9 / 10);
}

TEST(Supervoxels, EmptyAndAllMissingCloudsGiveNoSegment) {
  core::Cloud c;
  c.width = 4;
  c.points.resize(4);  // NaN points
  EXPECT_TRUE(segment(c, SupervoxelOptions{}).segments.empty());
  EXPECT_TRUE(segment(core::Cloud{}, SupervoxelOptions{}).segments.empty());
}

TEST(Supervoxels, MinVoxelsDropsSmallSegmentsAndKeepsIdsDense) {
  const core::Cloud c = two_patches();
  SupervoxelOptions o;
  const std::size_t all = segment(c, o).segments.size();
  o.min_voxels = 40;
  const core::Segmentation s = segment(c, o);
  EXPECT_LT(s.segments.size(), all);
  for (std::size_t i = 0; i < s.segments.size(); ++i) {
    EXPECT_EQ(s.segments[i].id, i);
    EXPECT_GE(s.segments[i].voxel_indices.size(), 40u);
  }
}

TEST(Supervoxels, SameInputGivesTheSameSegmentation) {
  AFFMAP_REQUIRE_REAL_DATA();
  const core::Cloud c = load_cloud(real_data("mosd/learn9.pcd"));
  const core::Segmentation a = segment(c, SupervoxelOptions{});
  const core::Segmentation b = segment(c, SupervoxelOptions{});
  ASSERT_EQ(a.segments.size(), b.segments.size());
  EXPECT_EQ(a.adjacency, b.adjacency);
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    EXPECT_EQ(a.segments[i].point_indices, b.segments[i].point_indices);
    EXPECT_EQ(a.segments[i].voxel_indices, b.segments[i].voxel_indices);
    EXPECT_EQ(a.segments[i].centroid, b.segments[i].centroid);
  }
}

// Measured with Debian 12's PCL 1.13 at the default options (voxel 8 mm, seed
// 5 cm, no camera transform), object-level truth (the table, each object):
//   scene    segments  UE      pure (≥ 90% one region)
//   learn6   536       0.0033  0.993
//   learn7   522       0.0053  0.992
//   learn9   520       0.0026  0.996
//   learn10  515       0.0019  1.000
//   learn11  537       0.0041  0.996
//   learn12  544       0.0049  0.994
//   learn14  540       0.0036  0.996
//   learn15  541       0.0032  0.996
//   learn33  687       0.0156  0.984   (bowls, mugs, a tin: the hardest)
// UE is Neubert & Protzel's corrected under-segmentation error.
TEST(Supervoxels, MosdSupervoxelsRespectObjectBoundaries) {
  AFFMAP_REQUIRE_REAL_DATA();
  for (const char* name : {"learn6", "learn7", "learn9", "learn10", "learn11", "learn12",
                           "learn14", "learn15", "learn33"}) {
    SCOPED_TRACE(name);
    const core::Cloud c = load_cloud(real_data(std::string("mosd/") + name + ".pcd"));
    std::vector<std::uint32_t> truth(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) truth[i] = mosd_object(c.labels[i]);
    const core::Segmentation s = segment(c, SupervoxelOptions{});
    const testing::Quality q = testing::quality(s, truth);
    std::printf("[ measured ] %-8s segments %4zu  UE %.4f  pure %.3f\n", name, q.segments,
                q.undersegmentation_error, q.pure_fraction);
    EXPECT_GT(q.segments, 300u);
    EXPECT_LT(q.undersegmentation_error, 0.025);
    EXPECT_GE(q.pure_fraction, 0.97);
  }
}

}  // namespace
}  // namespace affmap::engine::perception
