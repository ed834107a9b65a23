#pragma once
/// @file
/// Parameters of the Collaborative Mixture Models classifier.

#include <cstdint>

#include <nlohmann/json_fwd.hpp>

namespace affmap::engine::cmm {

/// Every parameter of a Model, with the seed paper's defaults.
struct Options {
  /// Level of the Fisher intersection test (seed paper: 0.6). A larger alpha
  /// shrinks the prediction ellipsoid, so splits and merges are rarer.
  /// Range (0, 1).
  double alpha = 0.6;
  /// Maximum number of components per class (seed paper: 4). At K_max a
  /// class's components only merge. Range [1, 64].
  int k_max = 4;
  /// Variance c of the isotropic covariance c·I of a component created from
  /// one sample, in squared feature units. It is also the prior the sample
  /// covariance is shrunk toward with the weight of one sample, which keeps
  /// every covariance positive definite: Σ = ((n−1)·S + c·I) / n.
  /// Range (0, 1e6].
  double initial_variance = 0.01;
  /// Seed of the model's random generator (the random component picked for a
  /// split/merge attempt after each update).
  std::uint64_t seed = 0;

  /// @throw affmap::Error naming the field and its value when out of range
  void validate() const;
};

/// {"alpha":…, "k_max":…, "initial_variance":…, "seed":…}
nlohmann::json to_json(const Options& options);

/// Reads the fields present over the defaults, then validates.
/// @throw affmap::Error on an unknown key, a wrong type or an out-of-range value,
///        naming the key
Options options_from_json(const nlohmann::json& json);

}  // namespace affmap::engine::cmm
