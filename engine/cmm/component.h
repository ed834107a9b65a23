#pragma once
/// @file
/// One Gaussian component of a class's mixture, and the samples it owns.

#include <cstddef>
#include <vector>

#include "engine/cmm/gaussian.h"
#include "engine/core/feature.h"
#include "engine/core/label.h"

namespace affmap::engine::cmm {

/// A component C_k: the samples assigned to it (indices into the model's
/// sample list, in the order they joined) and the normal estimated from them.
struct Component {
  core::Label label = core::Label::no_effect;
  std::vector<std::size_t> members;
  Gaussian gaussian;

  std::size_t size() const { return members.size(); }
};

/// Builds a component and estimates its Gaussian from the members' features.
/// @param features the model's features, indexed by members
/// @param rule how the covariance is formed (CovarianceRule)
Component make_component(core::Label label, std::vector<std::size_t> members,
                         const std::vector<core::Feature>& features, const CovarianceRule& rule);

/// make_component() with the paper's rule, Σ = (S + c·I) / n.
/// @param initial_variance c of Options
Component make_component(core::Label label, std::vector<std::size_t> members,
                         const std::vector<core::Feature>& features, double initial_variance);

}  // namespace affmap::engine::cmm
