#pragma once
/// @file
/// FPFH of every supervoxel at its centroid, searched locally: the
/// neighbourhood of a supervoxel is its own voxels and its adjacent
/// supervoxels' voxels, never the rest of the frame.
///
/// Two passes: (1) the SPFH of every voxel v of supervoxel j, over the voxels
/// of j and of its neighbours within the radius, with the VCCS normals —
/// the bins of PCL's pcl::computePairFeatures (computed by pair_bins.h
/// without trigonometry, bin for bin the same) and FPFHEstimation's binning
/// and 100/k scale, each unordered pair evaluated once for both of its voxels (PCL's
/// pair features are symmetric by construction) and counted in integers, so
/// the result is exact whatever the thread count; (2) the FPFH at the
/// centroid of supervoxel i: FPFHEstimation::weightPointSPFHSignature (1/d²
/// weights) over the SPFHs of the voxels of i and its neighbours within the
/// radius. Each SPFH is computed once and shared by every supervoxel that sees
/// it, and nothing searches the whole frame.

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
