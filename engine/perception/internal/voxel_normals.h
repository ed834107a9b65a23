#pragma once
/// @file
/// VCCS's voxel normals on OrganisedVoxels' arrays.

#include "engine/perception/internal/organised_voxels.h"

namespace affmap::engine::perception::internal {

/// The normal of the plane fitted to the voxel positions PCL's
/// computeVoxelData lists for voxel v — v, then for each u of v's closed
/// neighbourhood (v and its neighbours), u and u's closed neighbourhood, a
/// voxel counted once per path — flipped toward the camera at the origin.
/// Moments are summed in double about the first voxel; the plane's normal is
/// the eigenvector of the covariance's smallest eigenvalue. A voxel whose
/// neighbourhood spans no plane (its two smallest eigenvalues below 10⁻¹²
/// of the largest) faces the camera.
/// @param threads worker threads (the result does not depend on it)
void voxel_normals(OrganisedVoxels& voxels, int threads);

}  // namespace affmap::engine::perception::internal
