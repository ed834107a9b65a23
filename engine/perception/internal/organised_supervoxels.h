#pragma once
/// @file
/// VCCS supervoxels of an organised cloud on flat arrays (organised_voxels.h,
/// vccs_flow.h) instead of PCL's octree, assembled into the same
/// core::Segmentation as PCL's route (supervoxels.h).

#include <optional>

#include "engine/core/cloud.h"
#include "engine/core/segmentation.h"
#include "engine/perception/supervoxels.h"

namespace affmap::engine::perception::internal {

/// The segmentation of an organised cloud (height > 1), with segment()'s
/// layout and guarantees: PCL's VCCS's, bit for bit (voxels, normals,
/// seeds, flow, centroids); segments are ordered by seed label.
/// @param options validated
/// @return nullopt when the cloud spans more than 2^20 voxels on an axis
std::optional<core::Segmentation> organised_supervoxels(const core::Cloud& cloud,
                                                        const SupervoxelOptions& options);

}  // namespace affmap::engine::perception::internal
