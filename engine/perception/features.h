#pragma once
/// @file
/// The 48-d visual feature of a supervoxel (DESIGN.md step 3).
///
/// Layout of one feature (one column of describe()'s matrix):
///
/// | rows    | what                                                        |
/// |---------|-------------------------------------------------------------|
/// | 0–4     | L* histogram, 5 bins of width 20 over [0, 100]              |
/// | 5–9     | a* histogram, 5 bins of width 51 over [−128, 127]           |
/// | 10–14   | b* histogram, 5 bins of width 51 over [−128, 127]           |
/// | 15–25   | FPFH f1 = θ = atan2(w·n₂, u·n₂), 11 bins over [−π, π]      |
/// | 26–36   | FPFH f2 = α = v·n₂, 11 bins over [−1, 1]                     |
/// | 37–47   | FPFH f3 = φ = u·(p₂−p₁)/‖p₂−p₁‖, 11 bins over [−1, 1]        |
///
/// Each Lab channel histogram counts the supervoxel's input points (its
/// voxels when it has no point indices) and sums to 1; values outside a range
/// go to the end bins. The FPFH uses PCL's FPFHEstimation pieces (its SPFH
/// and its 1/d² weighting; Darboux frame u = n₁, v = u × (p₂−p₁)/‖p₂−p₁‖,
/// w = u × v) at the supervoxel centroid, over the voxels of the supervoxel
/// and of its adjacent supervoxels, with the VCCS voxel normals, radius =
/// the seed resolution. The SPFH of a voxel is computed once, over the voxels
/// of its own supervoxel and that one's neighbours (see
/// internal/local_fpfh.h). PCL's sub-histograms sum to 100; here they are
/// divided by 100 so each sums to 1 and every value is in [0, 1]. A centroid
/// without voxels within the radius gets
/// an all-zero FPFH.

#include <cstddef>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "engine/core/cloud.h"
#include "engine/core/segmentation.h"

namespace affmap::engine::perception {

/// Dimension and block offsets of the feature layout above.
constexpr std::size_t kFeatureDimension = 48;
constexpr std::size_t kLabBins = 5;
constexpr std::size_t kLabOffset = 0;
constexpr std::size_t kFpfhOffset = 15;
constexpr std::size_t kFpfhSize = 33;

struct FeatureOptions {
  /// FPFH search radius, metres: the supervoxels' seed resolution. Range
  /// [0.005, 1].
  float fpfh_radius = 0.05f;
  /// Worker threads for the per-supervoxel work (the result does not depend
  /// on it). Range [1, 64].
  int threads = 2;

  /// @throw affmap::Error naming the field and its value when out of range
  void validate() const;
};

/// {"fpfh_radius":…, "threads":…}
nlohmann::json to_json(const FeatureOptions& options);
/// @throw affmap::Error on an unknown key, a wrong type or a bad value, naming the key
FeatureOptions feature_options_from_json(const nlohmann::json& json);

/// The Lab part (rows 0–14) of one feature, from colours.
/// @param cloud points whose colours are counted
/// @param indices which points (all of them when empty)
Eigen::VectorXf lab_histogram(const core::Cloud& cloud, const std::vector<std::uint32_t>& indices);

/// Features of every segment: a 48 × N matrix, column i for segment i.
/// @param cloud the cloud that was segmented (for the points' colours)
/// @param segmentation segment()'s output for `cloud`; needs voxel_normals
/// @throw affmap::Error when the options are invalid or the segmentation does
///        not fit the cloud (a point index out of range, missing voxel normals)
Eigen::MatrixXf describe(const core::Cloud& cloud, const core::Segmentation& segmentation,
                         const FeatureOptions& options);

}  // namespace affmap::engine::perception
