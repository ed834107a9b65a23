#pragma once
/// @file
/// Supervoxels of one frame and their adjacency graph.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "engine/core/cloud.h"

namespace affmap::core {

/// One supervoxel. Ids are dense, 0..N−1, the position in
/// Segmentation::segments.
struct Segment {
  std::uint32_t id = 0;
  /// Centroid and unit normal, metres, in the cloud's frame.
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  /// Indices into Segmentation::voxels.
  std::vector<std::uint32_t> voxel_indices;
  /// Indices into the input cloud's points.
  std::vector<std::uint32_t> point_indices;
};

struct Segmentation {
  /// Voxel centroids with their mean colour (unorganised cloud).
  Cloud voxels;
  /// Unit normal of each voxel (same order as voxels.points), facing the
  /// camera; empty when the segmenter does not estimate normals.
  std::vector<Eigen::Vector3f> voxel_normals;
  std::vector<Segment> segments;
  /// adjacency[i]: ids of the segments adjacent to segment i, ascending.
  std::vector<std::vector<std::uint32_t>> adjacency;
};

}  // namespace affmap::core
