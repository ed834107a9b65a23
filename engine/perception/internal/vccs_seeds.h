#pragma once
/// @file
/// VCCS's seeds on OrganisedVoxels' arrays, placed as PCL's
/// SupervoxelClustering::selectInitialSupervoxelSeeds places them.
///
/// PCL puts the voxel positions, in voxel order (the voxel octree's
/// depth-first order, OrganisedVoxels' numbering), into an octree of seed_resolution cells whose bounding box
/// starts around the first position and grows as later ones fall outside;
/// the seed of each occupied cell is the voxel nearest the cell's centre, kept
/// when more than 0.05·π·(seed/2)²/voxel² voxels (1/20 of a planar slice)
/// lie closer than seed/2 to it. Seeds come in the seed octree's depth-first
/// order, which numbers the supervoxels. The same lattice, the same cells
/// and the same order here, from a hash of the cells and their neighbours
/// instead of an octree and a k-d tree. A voxel nearest several cell
/// centres seeds each of them, as in PCL (the flow, vccs_flow.h, then
/// shares it as PCL does).

#include <cstdint>
#include <vector>

#include "engine/perception/internal/organised_voxels.h"

namespace affmap::engine::perception::internal {

/// Seed voxels, in label order. Needs voxels' keys and positions.
std::vector<std::uint32_t> select_seeds(const OrganisedVoxels& voxels, float voxel_resolution,
                                        float seed_resolution);

}  // namespace affmap::engine::perception::internal
