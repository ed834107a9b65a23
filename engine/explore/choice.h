#pragma once
/// @file
/// Drawing the next target from a choice distribution.

#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "engine/core/rng.h"
#include "engine/explore/exploration_options.h"

namespace affmap::engine::explore {

/// Roulette-wheel selection: index i with probability w_i / Σ w over the
/// allowed entries (one uniform draw). When every allowed weight is zero,
/// falls back to a uniform choice among the allowed entries.
/// @param weights non-negative, finite
/// @param allowed same size as weights; false excludes an entry
/// @return nullopt when nothing is allowed
std::optional<std::size_t> roulette(const Eigen::VectorXd& weights, const std::vector<bool>& allowed,
                                    core::Rng& rng);

/// The choice weights with coverage (ExplorationOptions: Coverage):
///   w'_i = (w_i + floor · mean(w)) · exp(−n_i / visits),
/// n_i the places in `visited` within `radius` of `centres[i]`.
/// @param weights one per supervoxel, non-negative
/// @param centres the supervoxels' centroids, same frame as `visited`
Eigen::VectorXd covered(const Eigen::VectorXd& weights, const std::vector<Eigen::Vector3f>& centres,
                        const std::vector<Eigen::Vector3f>& visited, const Coverage& coverage);

/// Uniform choice among the allowed entries (one draw).
/// @return nullopt when nothing is allowed
std::optional<std::size_t> uniform_choice(const std::vector<bool>& allowed, core::Rng& rng);

}  // namespace affmap::engine::explore
