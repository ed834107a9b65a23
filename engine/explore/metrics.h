#pragma once
/// @file
/// Quality of a relevance map against ground truth, as the seed paper
/// measures it: soft counts over the supervoxels of the current scene.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "engine/core/segmentation.h"

namespace affmap::engine::explore {

/// Soft confusion counts: with p_i the predicted probability of supervoxel i
/// and y_i ∈ {0, 1} its truth,
///   tp = Σ p_i y_i,  fp = Σ p_i (1 − y_i),  fn = Σ (1 − p_i) y_i,  tn = Σ (1 − p_i)(1 − y_i).
struct SoftCounts {
  double tp = 0, fp = 0, fn = 0, tn = 0;
};

/// precision = tp / (tp + fp), recall = tp / (tp + fn),
/// balanced accuracy = (tp / (tp + fn) + tn / (tn + fp)) / 2.
/// A value whose denominator is zero is undefined (nullopt), never 0 or NaN.
struct Quality {
  SoftCounts counts;
  std::optional<double> precision;
  std::optional<double> recall;
  std::optional<double> balanced_accuracy;
};

/// @param probability per supervoxel, in [0, 1]
/// @param truth per supervoxel, same size
Quality soft_quality(const Eigen::VectorXd& probability, const std::vector<bool>& truth);

/// Supervoxel truth from per-point truth: a supervoxel affords the affordance
/// when more than half of its points do.
/// @param point_truth one value per point of the segmented cloud (non-zero = true)
/// @throw affmap::Error when a segment indexes a point beyond point_truth
std::vector<bool> segment_truth(const core::Segmentation& segmentation,
                                const std::vector<std::uint8_t>& point_truth);

}  // namespace affmap::engine::explore
