#include "engine/perception/supervoxels.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/perception/cloud_io.h"
#include "engine/perception/segmentation_quality.h"
#include "tests/engine/perception/real_data.h"
#include "tests/engine/perception/segmentation_invariants.h"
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
  // The organised route by default: PCL's result, bit for bit, faster.
  EXPECT_EQ(o.method, SupervoxelMethod::organised);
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
            "unknown supervoxel option \"seed\" (expected method, voxel_resolution, seed_resolution, "
            "colour_importance, spatial_importance, normal_importance, min_voxels, "
            "single_camera_transform, threads)");
  o.method = SupervoxelMethod::organised;
  o.threads = 3;
  const SupervoxelOptions organised = supervoxel_options_from_json(to_json(o));
  EXPECT_EQ(organised.method, SupervoxelMethod::organised);
  EXPECT_EQ(organised.threads, 3);
  EXPECT_EQ(to_json(o)["method"], "organised");
  EXPECT_EQ(message_of([] { supervoxel_options_from_json({{"method", "octree"}}); }),
            "supervoxel option method must be \"pcl\" or \"organised\", got \"octree\"");
  EXPECT_EQ(message_of([] { supervoxel_options_from_json({{"method", 1}}); }),
            "supervoxel option method must be a string (\"pcl\" or \"organised\")");
  EXPECT_EQ(message_of([] { supervoxel_options_from_json({{"threads", 0}}); }),
            "supervoxel option threads must be in [1, 64], got 0");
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
    const SegmentationQuality q = segmentation_quality(s, truth, c.width, c.height);
    std::printf("[ measured ] %-8s segments %4zu  UE %.4f  pure %.3f\n", name, q.segments,
                q.undersegmentation_error, q.pure_fraction);
    EXPECT_GT(q.segments, 300u);
    EXPECT_LT(q.undersegmentation_error, 0.025);
    EXPECT_GE(q.pure_fraction, 0.97);
  }
}

SupervoxelOptions pcls() {
  SupervoxelOptions o;
  o.method = SupervoxelMethod::pcl;
  return o;
}

SupervoxelOptions organised(int threads = 2) {
  SupervoxelOptions o;
  o.method = SupervoxelMethod::organised;
  o.threads = threads;
  return o;
}

/// An organised 160 × 120 view at 1 m of a grey plane with a red box 6 cm
/// proud of it and a blue one further back, 2 mm pixels.
core::Cloud organised_scene() {
  core::Cloud c;
  c.width = 160;
  c.height = 120;
  for (std::uint32_t v = 0; v < c.height; ++v) {
    for (std::uint32_t u = 0; u < c.width; ++u) {
      core::Point p;
      p.x = -0.16f + 0.002f * static_cast<float>(u);
      p.y = -0.12f + 0.002f * static_cast<float>(v);
      const bool red = std::abs(p.x + 0.06f) < 0.04f && std::abs(p.y) < 0.05f;
      const bool blue = std::abs(p.x - 0.08f) < 0.03f && std::abs(p.y + 0.02f) < 0.04f;
      p.z = red ? 0.94f : blue ? 0.97f : 1.0f;
      p.r = red ? 210 : blue ? 30 : 140;
      p.g = red ? 40 : blue ? 60 : 140;
      p.b = red ? 30 : blue ? 200 : 140;
      if ((u * 31 + v * 17) % 53 == 0) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();  // missing returns
      c.points.push_back(p);
    }
  }
  return c;
}

TEST(OrganisedSupervoxels, KeepTheLayoutSegmentPromises) {
  const core::Cloud c = organised_scene();
  const core::Segmentation s = segment(c, organised());
  ASSERT_GE(s.segments.size(), 6u);
  testing::expect_segmentation_invariants(c, s, 6);
  // Each supervoxel keeps to one surface.
  for (const core::Segment& seg : s.segments) {
    std::size_t red = 0;
    for (std::uint32_t i : seg.point_indices) red += c.points[i].r > 200;
    EXPECT_TRUE(red <= seg.point_indices.size() / 10 || red >= seg.point_indices.size() * 9 / 10)
        << "segment " << seg.id << ": " << red << " red of " << seg.point_indices.size();
  }
}

TEST(OrganisedSupervoxels, AreTheSameWhateverTheThreadsAndFromCallToCall) {
  const core::Cloud c = organised_scene();
  const core::Segmentation one = segment(c, organised(1));
  testing::expect_identical(one, segment(c, organised(2)));
  testing::expect_identical(one, segment(c, organised(4)));
  testing::expect_identical(one, segment(c, organised(1)));
}

TEST(OrganisedSupervoxels, AnUnorganisedCloudGoesToPcls) {
  const core::Cloud c = two_patches();  // height 1
  testing::expect_identical(segment(c, pcls()), segment(c, organised()));
}

TEST(OrganisedSupervoxels, EmptyAndAllMissingCloudsGiveNoSegment) {
  core::Cloud c;
  c.width = 4;
  c.height = 2;
  c.points.resize(8);  // NaN points
  EXPECT_TRUE(segment(c, organised()).segments.empty());
}

// The reference is PCL's VCCS on the same mOSD frames: under-segmentation
// error, boundary recall and purity within 10 % of its, a similar count of
// supervoxels (within 10 %), and the same result from 1 and 2 threads.
TEST(OrganisedSupervoxels, MatchPclsQualityOnTheMosdFrames) {
  AFFMAP_REQUIRE_REAL_DATA();
  for (const char* name : {"learn6", "learn9", "learn12", "learn15", "learn33"}) {
    SCOPED_TRACE(name);
    const core::Cloud c = load_cloud(real_data(std::string("mosd/") + name + ".pcd"));
    std::vector<std::uint32_t> truth(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) truth[i] = mosd_object(c.labels[i]);
    const core::Segmentation ref = segment(c, pcls());
    const core::Segmentation ours = segment(c, organised(2));
    testing::expect_segmentation_invariants(c, ours, SupervoxelOptions{}.min_voxels);
    testing::expect_identical(ours, segment(c, organised(1)));
    // PCL's own, bit for bit: the same voxels, normals, flow and segments.
    testing::expect_identical(ours, ref);
    const SegmentationQuality a = segmentation_quality(ref, truth, c.width, c.height);
    const SegmentationQuality b = segmentation_quality(ours, truth, c.width, c.height);
    std::printf("[ measured ] %-8s pcl: %zu segments UE %.4f BR %.3f purity %.4f | organised: %zu segments UE %.4f "
                "BR %.3f purity %.4f\n",
                name, a.segments, a.undersegmentation_error, a.boundary_recall, a.purity, b.segments,
                b.undersegmentation_error, b.boundary_recall, b.purity);
    EXPECT_NEAR(static_cast<double>(b.segments), static_cast<double>(a.segments), 0.1 * a.segments);
    EXPECT_LE(b.undersegmentation_error, 1.1 * a.undersegmentation_error + 1e-4);
    EXPECT_GE(b.boundary_recall, 0.9 * a.boundary_recall);
    EXPECT_GE(b.purity, 0.9 * a.purity);
  }
}

}  // namespace
}  // namespace affmap::engine::perception
