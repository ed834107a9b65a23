#pragma once
/// @file
/// The naive PCL route to the same FPFH, kept as the baseline that
/// scripts/bench-perception measures describe() against: normals re-estimated
/// with NormalEstimationOMP over the whole voxel cloud, then
/// FPFHEstimationOMP at the supervoxel centroids searching the whole voxel
/// cloud. Same layout as describe() (Lab rows from lab_histogram()).

#include <Eigen/Core>

#include "engine/core/cloud.h"
#include "engine/core/segmentation.h"
#include "engine/perception/features.h"

namespace affmap::engine::perception {

/// @param normal_radius radius of the normal estimation, metres (> 0)
/// @throw affmap::Error as describe(), or on a non-positive normal radius
Eigen::MatrixXf describe_naive(const core::Cloud& cloud, const core::Segmentation& segmentation,
                               const FeatureOptions& options, float normal_radius = 0.02f);

}  // namespace affmap::engine::perception
