#pragma once
/// @file
/// Relevance maps (DESIGN.md step 4): one probability per supervoxel that an
/// action there produces its effect, and their composition for composite
/// affordances (seed paper: the relevance of an affordance that requires
/// others is multiplied by theirs, e.g. lift × push).

#include <cstddef>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "engine/core/feature.h"
#include "engine/core/segmentation.h"

namespace affmap::engine::perception {

/// P(effect | x) for one feature; must return a value in [0, 1]. The CMM's
/// Model::probability is one.
using Scorer = std::function<double(const core::Feature&)>;
/// Scores every column of a feature matrix at once (e.g. cmm::Model::evaluate).
using BatchScorer = std::function<Eigen::VectorXd(const Eigen::MatrixXf&)>;

/// One weight per supervoxel: scorer(features.col(i)).
/// @param features kFeatureDimension × N (describe()'s output)
/// @throw affmap::Error when the scorer returns a value outside [0, 1] or
///        NaN, naming the supervoxel and value
Eigen::VectorXf relevance_map(const Eigen::MatrixXf& features, const Scorer& scorer);

/// As relevance_map with a batch scorer.
/// @throw affmap::Error when it returns the wrong count or a value outside [0, 1]
Eigen::VectorXf relevance_map(const Eigen::MatrixXf& features, const BatchScorer& scorer);

/// The relevance of a composite affordance: own ⊙ Π required (element-wise).
/// @throw affmap::Error when the sizes differ
Eigen::VectorXf compose(const Eigen::VectorXf& own, const std::vector<Eigen::VectorXf>& required);

/// Per-point values of a per-segment map, for display and export: point i
/// gets the value of its segment, `outside` when it is in none.
/// @param point_count size of the cloud that was segmented
/// @throw affmap::Error when the map's size is not the segment count
std::vector<float> to_points(const core::Segmentation& segmentation, const Eigen::VectorXf& map,
                             std::size_t point_count, float outside = 0.0f);

}  // namespace affmap::engine::perception
