#pragma once
/// @file
/// Parameters of the Collaborative Mixture Models classifier.

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace affmap::engine::cmm {

/// How a component's covariance is estimated from its n members, whose
/// scatter about their mean is S = Σᵢ(xᵢ−μ)(xᵢ−μ)ᵀ (see gaussian.h).
enum class CovarianceEstimator {
  /// The seed paper's: Σ = (S + c·I) / n, with c = initial_variance.
  paper,
  /// Shrunk toward a prior scale Ψ_c estimated from all the samples of the
  /// component's class: Σ = (S + ν₀·Ψ_c) / (n + ν₀), ν₀ = prior_strength · p
  /// (covariance_prior.h). Free of any variance set by the user; distances,
  /// tests and decisions are invariant to the features' scale.
  prior,
};

/// The unit the class densities Γ(x) are measured in, which sets what the
/// "1 +" terms of P(e|x) = (1 + Γe) / (2 + Γe + Γē) weigh.
enum class DensityUnit {
  /// Per unit volume of feature space (the seed paper): P depends on the
  /// features' scale.
  feature,
  /// The densities of the features rescaled to a mean variance of 0.01 per
  /// dimension (the scale the paper's c = 0.01 assumes): log Γ is raised by
  /// (p/2)·log(v̄/0.01), v̄ the mean variance per dimension of all samples seen
  /// (mean_variance()). With the prior estimator, P is then invariant to the
  /// features' scale too; at v̄ ≈ 0.01 it is the feature unit's.
  data,
};

/// Every parameter of a Model, with the seed paper's defaults.
struct Options {
  /// Level of the Fisher intersection test (seed paper: 0.6). A larger alpha
  /// shrinks the prediction ellipsoid, so splits and merges are rarer.
  /// Range (0, 1).
  double alpha = 0.6;
  /// Maximum number of components per class (seed paper: 4). At K_max a
  /// class's components only merge. Range [1, 64].
  int k_max = 4;
  /// Covariance estimator of every component (the seed paper's by default).
  CovarianceEstimator covariance = CovarianceEstimator::paper;
  /// Paper estimator only: variance c of the isotropic covariance c·I of a
  /// component created from one sample, in squared feature units. It is also
  /// the prior the sample covariance is shrunk toward with the weight of one
  /// sample, which keeps every covariance positive definite:
  /// Σ = ((n−1)·S + c·I) / n. Range (0, 1e6].
  double initial_variance = 0.01;
  /// Prior estimator only: the weight ν₀ of the prior scale Ψ_c, in samples,
  /// as a multiple of the dimension p (ν₀ = prior_strength · p): a component
  /// of n = ν₀ samples is half its own scatter, half the prior. Range
  /// [0.05, 100].
  double prior_strength = 1.0;
  /// Unit of the densities in P(e|x) (feature: the seed paper's).
  DensityUnit density_unit = DensityUnit::feature;
  /// Seed of the model's random generator (the random component picked for a
  /// split/merge attempt after each update).
  std::uint64_t seed = 0;

  /// @throw affmap::Error naming the field and its value when out of range
  void validate() const;
};

/// "paper" / "prior"
const char* to_string(CovarianceEstimator estimator);
/// "feature" / "data"
const char* to_string(DensityUnit unit);

/// {"alpha":…, "k_max":…, "covariance":…, "initial_variance":…,
///  "prior_strength":…, "density_unit":…, "seed":…}
nlohmann::json to_json(const Options& options);

/// Reads the fields present over the defaults, then validates.
/// @throw affmap::Error on an unknown key, a wrong type or an out-of-range value,
///        naming the key
Options options_from_json(const nlohmann::json& json);

/// Parses a covariance estimator's name.
/// @throw affmap::Error naming the value and the accepted ones
CovarianceEstimator covariance_estimator_from_string(const std::string& name);
/// Parses a density unit's name.
/// @throw affmap::Error naming the value and the accepted ones
DensityUnit density_unit_from_string(const std::string& name);

}  // namespace affmap::engine::cmm
