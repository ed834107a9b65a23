#pragma once
/// @file
/// The voxel grid of a cloud, as VCCS builds it, in flat arrays: each point
/// keyed by its integer voxel coordinates through a hash (voxel_hash.h; the
/// points of a grid row mostly repeat the previous key), the voxels'
/// 26-neighbourhoods found by one sweep over their keys sorted (z, y, x),
/// and the voxels numbered in PCL's order, the voxel octree's depth-first
/// order (ascending Morton code of the keys), which also keeps a
/// supervoxel's voxels close in memory (normals: voxel_normals.h).
///
/// The same voxels as PCL's OctreePointCloudAdjacency: the grid's origin is
/// the minimum of the valid points (of their (x/z, y/z, ln z) with the camera
/// transform) moved to centre them in a power-of-two cube of voxels, the key
/// of a point is ⌊(p − origin) / resolution⌋ computed in double, a voxel's
/// position is the mean of its points (summed in float in point order) and
/// its colour the mean r, g, b; two voxels are neighbours when their keys
/// differ by at most 1 on each axis.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "engine/core/cloud.h"

namespace affmap::engine::perception::internal {

struct OrganisedVoxels {
  /// Per voxel, in ascending Morton code of the key (x the most significant
  /// bit of each triple): the order of PCL's voxel octree.
  std::vector<Eigen::Vector3i> key;
  /// Mean position, metres, camera frame.
  std::vector<Eigen::Vector3f> xyz;
  /// Mean colour, r, g, b in [0, 255].
  std::vector<Eigen::Vector3f> rgb;
  /// Unit normal facing the camera (voxel_normals.h); empty before.
  std::vector<Eigen::Vector3f> normal;
  /// Per input point: its voxel, or −1 (missing point).
  std::vector<std::int32_t> voxel_of_point;
  /// Neighbours of voxel v (v itself excluded), by key offset (dz, dy, dx)
  /// ascending: neighbours[neighbour_begin[v] .. neighbour_begin[v + 1]).
  std::vector<std::uint32_t> neighbour_begin;
  std::vector<std::uint32_t> neighbours;

  std::size_t size() const { return xyz.size(); }
};

/// Voxelises a cloud and finds the voxels' neighbours.
/// @param camera_transform key the points by (x/z, y/z, ln z) (PCL's single
///        camera transform); positions stay in metres
/// @return false (out untouched) when the cloud spans more than 2^20 voxels
///         on an axis; the caller then uses another method
bool voxelise(const core::Cloud& cloud, float resolution, bool camera_transform, OrganisedVoxels& out);

}  // namespace affmap::engine::perception::internal
