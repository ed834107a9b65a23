#pragma once
/// @file
/// VCCS's voxel normals on OrganisedVoxels' arrays.

#include "engine/perception/internal/organised_voxels.h"

namespace affmap::engine::perception::internal {

/// VCCS's normal of voxel v, as PCL's computeVoxelData computes it and with
/// its functions: the plane fitted (pcl::computePointNormal) to the voxel
/// positions it lists — v, then for each u of v's closed neighbourhood (v
/// and its neighbours, in the order of PCL's neighbour search: key offsets
/// dx, then dy, then dz ascending), u and u's closed neighbourhood, a voxel
/// counted once per path — flipped toward the camera at the origin with
/// its 4th lane zeroed and normalised as a 4-vector. The moments are PCL's
/// float sums in PCL's order, the
/// plane PCL's solvePlaneParameters: each voxel's normal is PCL's bit for
/// bit.
/// @param threads worker threads (the result does not depend on it)
void voxel_normals(OrganisedVoxels& voxels, int threads);

}  // namespace affmap::engine::perception::internal
