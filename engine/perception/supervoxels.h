#pragma once
/// @file
/// VCCS supervoxels (Papon et al., CVPR 2013), returned as plain
/// core::Segmentation values: through PCL's SupervoxelClustering, or the same
/// method on the organised pixel grid and flat arrays
/// (internal/organised_supervoxels.h).

#include <cstdint>

#include <nlohmann/json_fwd.hpp>

#include "engine/core/cloud.h"
#include "engine/core/segmentation.h"

namespace affmap::engine::perception {

/// Which implementation of VCCS segment() runs. Both give the same result,
/// bit for bit (the organised route replays PCL's float operations in PCL's
/// order).
enum class SupervoxelMethod {
  /// PCL's SupervoxelClustering (octree, k-d tree), any cloud: the reference.
  pcl,
  /// The same method on an organised cloud's pixel grid: voxels in a hash of
  /// integer coordinates, their neighbours through the pixel grid, the flow
  /// on flat arrays; about four times faster on a Kinect frame. Unorganised
  /// clouds (height 1) go to PCL's.
  organised,
};

/// VCCS parameters, DESIGN.md's defaults.
struct SupervoxelOptions {
  /// JSON "pcl" or "organised".
  SupervoxelMethod method = SupervoxelMethod::organised;
  /// Voxel edge, metres. Range [0.001, 0.1].
  float voxel_resolution = 0.008f;
  /// Seed spacing, metres; also the FPFH radius of the features.
  /// Range [2 × voxel_resolution, 1].
  float seed_resolution = 0.05f;
  /// Weights of the colour, spatial and normal distances. Each in [0, 10],
  /// not all zero.
  float colour_importance = 0.2f;
  float spatial_importance = 0.4f;
  float normal_importance = 0.4f;
  /// Supervoxels with fewer voxels are dropped (their points get no
  /// segment). Range [1, 100000].
  std::uint32_t min_voxels = 6;
  /// PCL's single-camera transform (x/z, y/z, ln z) makes voxels grow with
  /// depth as a Kinect's resolution does. Off by default: voxel sizes stay in
  /// metres, which the FPFH radius and the explorer's action targets assume.
  bool single_camera_transform = false;
  /// Worker threads of the organised method's data-parallel steps (the
  /// result does not depend on it; PCL's method runs on one). Range [1, 64].
  int threads = 2;

  /// @throw affmap::Error naming the field and its value when out of range
  void validate() const;
};

/// {"method":…, "voxel_resolution":…, "seed_resolution":…, "colour_importance":…,
///  "spatial_importance":…, "normal_importance":…, "min_voxels":…,
///  "single_camera_transform":…, "threads":…}
nlohmann::json to_json(const SupervoxelOptions& options);
/// Reads the keys present over the defaults, then validates.
/// @throw affmap::Error on an unknown key, a wrong type or a bad value, naming the key
SupervoxelOptions supervoxel_options_from_json(const nlohmann::json& json);

/// Segments a cloud (organised or not; missing points are skipped) into
/// supervoxels.
///
/// The result is deterministic for a given input: segments are ordered by
/// their seed's label, renumbered densely 0..N−1 after the small ones are
/// dropped.
/// Segmentation::voxels holds the voxels of the kept segments, segment by
/// segment (each Segment::voxel_indices is one contiguous ascending range),
/// with their mean colour; voxel_normals their VCCS normals (facing the
/// camera at the origin). Segment::point_indices are ascending indices of
/// `cloud`. Segment::normal faces the camera. adjacency[i] is ascending.
/// A cloud with no valid point gives an empty segmentation. Each calling
/// thread keeps its working buffers between calls (PCL's: ~8 MB for a
/// 640×480 frame; the organised method's: ~2 MB) so that a frame loop does
/// not fault fresh pages in every time.
/// @param cloud input, camera frame, metres (usually crop()'s output)
/// @param options validated first
/// @throw affmap::Error when the options or the cloud are invalid
core::Segmentation segment(const core::Cloud& cloud, const SupervoxelOptions& options);

/// The segment id of every point of the cloud segment() was given, or -1 for
/// points in no kept segment.
/// @param point_count size of that cloud
std::vector<std::int32_t> point_segment_ids(const core::Segmentation& segmentation,
                                            std::size_t point_count);

}  // namespace affmap::engine::perception
