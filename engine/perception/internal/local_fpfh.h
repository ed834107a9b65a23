#pragma once
/// @file
/// FPFH of every supervoxel at its centroid, searched locally: the
/// neighbourhood of a supervoxel is its own voxels and its adjacent
/// supervoxels' voxels, never the rest of the frame.
///
/// Two passes with PCL's FPFHEstimation building blocks: (1) the SPFH of each
/// voxel v of supervoxel j over the voxels of j and its neighbours within the
/// radius, with the VCCS normals; (2) the FPFH at the centroid of supervoxel
/// i, PCL's 1/d² weighting of the SPFHs of the voxels of i and its neighbours
/// within the radius. Each SPFH is computed once and shared by every
/// supervoxel that sees it, which is what makes this faster than running
/// FPFHEstimation per supervoxel.

#include <Eigen/Core>

#include "engine/core/segmentation.h"

namespace affmap::engine::perception::internal {

/// 33 × N: column i is segment i's FPFH, each 11-bin sub-histogram summing to
/// 1 (all zeros when no voxel lies within the radius of the centroid).
/// @param segmentation with voxel_normals and adjacency filled
/// @param radius metres
/// @param threads worker threads (the result does not depend on it)
Eigen::MatrixXf local_fpfh(const core::Segmentation& segmentation, float radius, int threads);

}  // namespace affmap::engine::perception::internal
