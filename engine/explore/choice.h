#pragma once
/// @file
/// Drawing the next target from a choice distribution.

#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "engine/core/rng.h"

namespace affmap::engine::explore {

/// Roulette-wheel selection: index i with probability w_i / Σ w over the
/// allowed entries (one uniform draw). When every allowed weight is zero,
/// falls back to a uniform choice among the allowed entries.
/// @param weights non-negative, finite
/// @param allowed same size as weights; false excludes an entry
/// @return nullopt when nothing is allowed
std::optional<std::size_t> roulette(const Eigen::VectorXd& weights, const std::vector<bool>& allowed,
                                    core::Rng& rng);

/// Uniform choice among the allowed entries (one draw).
/// @return nullopt when nothing is allowed
std::optional<std::size_t> uniform_choice(const std::vector<bool>& allowed, core::Rng& rng);

}  // namespace affmap::engine::explore
