#pragma once
/// @file
/// VCCS's adjacency-constrained flow (Papon et al., CVPR 2013), as PCL's
/// SupervoxelClustering::expandSupervoxels runs it, on OrganisedVoxels'
/// arrays (seeds: vccs_seeds.h).
///
/// ⌊1.8·seed/voxel⌋ − 1 iterations; in each, every supervoxel in label
/// order looks at the neighbours of the voxels it owns and takes each whose
/// distance to its centroid,
///   D = wₙ(1 − |n_c·n_v|) + w_c‖rgb_c − rgb_v‖/255 + w_s‖p_c − p_v‖/seed,
/// is below the distance of the voxel's current claim; then every centroid
/// becomes the mean position and colour and the normalised sum of the
/// normals of its voxels. As in PCL: a voxel keeps the distance it was taken
/// at (not remeasured from its owner's moving centroid), the first iteration
/// measures from an all-zero centroid (so the seeds' first neighbours are
/// taken at a large distance, easily taken again), a seed voxel is held at
/// the "unclaimed" distance, and a supervoxel left without voxels is gone.
/// A voxel that seeds several supervoxels is owned by the last and held by
/// the others (in PCL: in each one's leaf set), which expand from it and
/// count it in their centroids until one of them takes it back.

#include <cstdint>
#include <vector>

#include "engine/perception/internal/organised_voxels.h"
#include "engine/perception/supervoxels.h"

namespace affmap::engine::perception::internal {

struct Flow {
  /// The supervoxel (index into seeds) of every voxel, or −1 for voxels no
  /// supervoxel reached.
  std::vector<std::int32_t> owner;
  /// Per supervoxel, the voxels it holds without owning them (ascending;
  /// nearly always none). PCL lists them among its voxels too: in its
  /// centroid, its normal and its adjacency, not in its points.
  std::vector<std::vector<std::uint32_t>> held;
};

/// Needs voxels' normals.
Flow flow(const OrganisedVoxels& voxels, const std::vector<std::uint32_t>& seeds, const SupervoxelOptions& options);

}  // namespace affmap::engine::perception::internal
