#pragma once
/// @file
/// Conversions between core::Cloud and PCL clouds (PCL headers: include from
/// .cpp files only).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "engine/core/cloud.h"

namespace affmap::engine::perception::internal {

/// Only the valid points, in order (alpha = 255); source receives the index in
/// `cloud` of each output point (ascending). Written into `reuse` (its storage
/// kept) when nobody else holds it, else into a new cloud; returns that cloud.
pcl::PointCloud<pcl::PointXYZRGBA>::Ptr to_pcl_rgba_valid(const core::Cloud& cloud,
                                                          std::vector<std::uint32_t>& source,
                                                          pcl::PointCloud<pcl::PointXYZRGBA>::Ptr& reuse);

/// Only the valid points, in order. indices (when not null) receives the
/// index in `cloud` of each output point.
pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl_xyz_valid(const core::Cloud& cloud,
                                                     std::vector<int>* indices);

}  // namespace affmap::engine::perception::internal
