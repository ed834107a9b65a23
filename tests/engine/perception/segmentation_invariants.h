#pragma once
/// @file
/// The layout every segment() result promises (supervoxels.h), checked with
/// GoogleTest assertions.

#include <algorithm>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/cloud.h"
#include "engine/core/segmentation.h"

namespace affmap::engine::perception::testing {

/// Dense ids; adjacency symmetric, ascending, without self-loops; every point
/// valid, in range and in at most one segment, ascending within a segment;
/// each segment's voxels one contiguous ascending range, segment after
/// segment, covering Segmentation::voxels; at least min_voxels voxels per
/// segment; unit normals facing the camera.
inline void expect_segmentation_invariants(const core::Cloud& cloud, const core::Segmentation& s,
                                           std::uint32_t min_voxels) {
  ASSERT_EQ(s.adjacency.size(), s.segments.size());
  ASSERT_EQ(s.voxel_normals.size(), s.voxels.size());
  EXPECT_EQ(s.voxels.width * s.voxels.height, s.voxels.size());
  std::vector<std::int32_t> owner(cloud.size(), -1);
  std::uint32_t next_voxel = 0;
  for (std::size_t i = 0; i < s.segments.size(); ++i) {
    const core::Segment& seg = s.segments[i];
    EXPECT_EQ(seg.id, i) << "ids are dense";
    EXPECT_GE(seg.voxel_indices.size(), min_voxels) << "segment " << i;
    for (std::uint32_t v : seg.voxel_indices) EXPECT_EQ(v, next_voxel++) << "segment " << i << "'s voxels";
    EXPECT_NEAR(seg.normal.norm(), 1.0f, 1e-4f);
    EXPECT_LE(seg.normal.dot(seg.centroid), 0.0f) << "segment " << i << "'s normal faces the camera";
    EXPECT_TRUE(std::is_sorted(seg.point_indices.begin(), seg.point_indices.end()));
    for (std::uint32_t p : seg.point_indices) {
      ASSERT_LT(p, cloud.size());
      EXPECT_TRUE(cloud.points[p].valid());
      EXPECT_EQ(owner[p], -1) << "point " << p << " is in segments " << owner[p] << " and " << i;
      owner[p] = static_cast<std::int32_t>(i);
    }
    const auto& adjacent = s.adjacency[i];
    EXPECT_TRUE(std::is_sorted(adjacent.begin(), adjacent.end()));
    EXPECT_EQ(std::adjacent_find(adjacent.begin(), adjacent.end()), adjacent.end()) << "no repeated neighbour";
    for (std::uint32_t j : adjacent) {
      ASSERT_LT(j, s.segments.size());
      EXPECT_NE(j, i) << "no self-loop";
      EXPECT_TRUE(std::binary_search(s.adjacency[j].begin(), s.adjacency[j].end(), static_cast<std::uint32_t>(i)))
          << "adjacency is symmetric: " << i << " - " << j;
    }
  }
  EXPECT_EQ(next_voxel, s.voxels.size()) << "the segments' voxels cover Segmentation::voxels";
  for (std::size_t v = 0; v < s.voxels.size(); ++v) {
    EXPECT_NEAR(s.voxel_normals[v].norm(), 1.0f, 1e-4f);
    const core::Point& p = s.voxels.points[v];
    EXPECT_LE(s.voxel_normals[v].dot(Eigen::Vector3f(p.x, p.y, p.z)), 1e-6f) << "voxel " << v << " faces the camera";
  }
}

/// Bit-for-bit equality of two segmentations.
inline void expect_identical(const core::Segmentation& a, const core::Segmentation& b) {
  ASSERT_EQ(a.segments.size(), b.segments.size());
  EXPECT_EQ(a.adjacency, b.adjacency);
  ASSERT_EQ(a.voxels.size(), b.voxels.size());
  for (std::size_t v = 0; v < a.voxels.size(); ++v) {
    const core::Point &p = a.voxels.points[v], &q = b.voxels.points[v];
    ASSERT_TRUE(p.x == q.x && p.y == q.y && p.z == q.z && p.r == q.r && p.g == q.g && p.b == q.b) << "voxel " << v;
    ASSERT_EQ(a.voxel_normals[v], b.voxel_normals[v]) << "voxel " << v;
  }
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    EXPECT_EQ(a.segments[i].point_indices, b.segments[i].point_indices) << "segment " << i;
    EXPECT_EQ(a.segments[i].voxel_indices, b.segments[i].voxel_indices) << "segment " << i;
    EXPECT_EQ(a.segments[i].centroid, b.segments[i].centroid) << "segment " << i;
    EXPECT_EQ(a.segments[i].normal, b.segments[i].normal) << "segment " << i;
  }
}

}  // namespace affmap::engine::perception::testing
