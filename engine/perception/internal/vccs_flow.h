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

#include <cstdint>
#include <vector>

#include "engine/perception/internal/organised_voxels.h"
#include "engine/perception/supervoxels.h"

namespace affmap::engine::perception::internal {

/// The supervoxel (index into seeds) of every voxel, or −1 for voxels no
/// supervoxel reached. Needs voxels' normals.
std::vector<std::int32_t> flow(const OrganisedVoxels& voxels, const std::vector<std::uint32_t>& seeds,
                               const SupervoxelOptions& options);

}  // namespace affmap::engine::perception::internal
