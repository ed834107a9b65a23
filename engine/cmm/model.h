#pragma once
/// @file
/// Collaborative Mixture Models (CMM): the online classifier of the seed
/// paper. Each class — effect e and no effect ē — is a Gaussian mixture
///   Γ(x) = Σ_k w_k N(x; μ_k, Σ_k),   w_k = |C_k| / Σ_i |C_i| (within the class),
/// and the probability of the effect is
///   P(e|x) = (1 + Γe(x)) / (2 + Γe(x) + Γē(x)),
/// evaluated in log space so that 48-d densities (e^±100 and beyond) neither
/// overflow nor underflow. Components are created, grown, split and merged
/// one sample at a time (see add()).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "engine/cmm/component.h"
#include "engine/cmm/covariance_prior.h"
#include "engine/cmm/intersection.h"
#include "engine/cmm/options.h"
#include "engine/core/feature.h"
#include "engine/core/label.h"
#include "engine/core/rng.h"
#include "engine/core/sample.h"

namespace affmap::engine::cmm {

/// Everything the exploration needs per point, from one pass over the
/// components.
struct Scores {
  Eigen::VectorXd probability;    ///< P(e|x)
  Eigen::VectorXd confidence;     ///< c(x), membership in the closest component
  Eigen::VectorXd uncertainty;    ///< u(x)
  Eigen::VectorXd choice_weight;  ///< u(x)·(1 − c(x))
};

/// How often the structure changed (kept in the state, for diagnostics).
struct Statistics {
  std::uint64_t splits = 0;
  std::uint64_t merges = 0;
};

class Model {
 public:
  /// An empty model: P(e|x) = 0.5 everywhere.
  /// @param dimension of every feature, ≥ 1
  /// @throw affmap::Error on dimension 0 or invalid options
  explicit Model(std::size_t dimension, Options options = {});

  /// A model trained on the samples in order, from a fresh generator seeded
  /// with options.seed: what relabelling a sample uses.
  /// @throw affmap::Error on a bad sample (naming its position)
  static Model rebuild(std::size_t dimension, const Options& options,
                       const std::vector<core::Sample>& samples);

  /// Learns one sample. The sample joins the closest component of its class
  /// (squared Mahalanobis distance under each component), or founds the
  /// class's first component (covariance c·I, or ν₀Ψ_c/(1 + ν₀) under the
  /// prior estimator). Under the prior estimator the sample then updates its
  /// class's Ψ_c (and a class's borrowed one, see class_prior_scale()) and
  /// every component of those classes is re-estimated with it. Then SPLIT is
  /// tried on that component and MERGE if it did not split; then the same on
  /// one random component of each class (effect first), drawn from the
  /// model's generator.
  /// - SPLIT: when the class has fewer than k_max components and the closest
  ///   component of the other class has its mean in this one's prediction
  ///   ellipsoid, the samples are shared between two new components by the
  ///   nearest-neighbour graph (split_by_nearest_neighbours); a connected
  ///   graph cancels the split.
  /// - MERGE: when the closest other component of the same class has its
  ///   mean in this one's prediction ellipsoid, the two become one.
  /// "Closest" is by squared Mahalanobis distance of the other mean under
  /// the candidate; both tests need n > p (intersects(), with the predictive
  /// of the covariance estimator, predictive()).
  /// @throw affmap::Error on a wrong size or a NaN/infinite value; the model
  ///        is then unchanged
  void add(const core::Feature& feature, core::Label label);

  /// P(e|x); 0.5 when both mixtures are empty.
  /// @throw affmap::Error on a bad feature
  double probability(const core::Feature& feature) const;
  /// Membership probability of x in its closest component (any class, by
  /// squared Mahalanobis distance): the chance that a new sample of that
  /// component lies at least as far (membership_probability()); 0 when the
  /// model is empty or that component has n ≤ p samples.
  double confidence(const core::Feature& feature) const;
  /// u(x) of the seed paper (see uncertainty()).
  double uncertainty(const core::Feature& feature) const;
  /// u(x)·(1 − c(x)), the weight of x in the choice distribution.
  double choice_weight(const core::Feature& feature) const;

  /// All four scores for many features at once (one column each); the same
  /// arithmetic as the single-point calls, bit for bit.
  /// @throw affmap::Error on a wrong row count or a NaN/infinite value
  Scores evaluate(const Eigen::MatrixXf& features) const;

  std::size_t dimension() const { return dimension_; }
  const Options& options() const { return options_; }
  std::size_t sample_count() const { return features_.size(); }
  std::size_t sample_count(core::Label label) const;
  std::size_t component_count(core::Label label) const;
  const std::vector<Component>& components() const { return components_; }
  const std::vector<core::Feature>& features() const { return features_; }
  const std::vector<core::Label>& labels() const { return labels_; }
  const Statistics& statistics() const { return statistics_; }
  /// Ψ_c of the components of a class (covariance_prior.h), from the
  /// samples seen so far; estimated under the prior estimator only, otherwise
  /// empty.
  const PriorScale& prior_scale(core::Label label) const { return priors_[core::to_int(label)]; }
  /// The law of a new sample's d² under a component of n samples, which the
  /// intersection test and the confidence use: the paper's F(p, n−p), or the
  /// prior estimator's F(p, ν₀+n−p+1); none when n ≤ p.
  std::optional<Predictive> predictive(std::size_t n) const;
  /// What is added to the log of every class density: 0 in feature units,
  /// (p/2)·log(v̄ / 0.01) in data units, v̄ the mean variance per dimension of
  /// all samples seen (mean_variance()): the densities of features rescaled
  /// to a variance of 0.01 (Options::density_unit).
  double log_density_unit() const { return log_unit_; }

  /// The complete state: options, dimension, every sample, every
  /// component's members, the generator's state and the statistics. Means
  /// and covariances are re-estimated from the members on load with the same
  /// arithmetic (and the class moments and Ψ_c from the samples in order),
  /// so a restored model predicts bit-identically and continues training
  /// identically.
  nlohmann::json to_json() const;
  /// @throw affmap::Error naming the first thing wrong (path and value) on a
  ///        state that is malformed, inconsistent or from a newer version
  static Model from_json(const nlohmann::json& json);
  /// to_json() as text.
  std::string to_json_string() const;
  /// from_json() of text.
  /// @throw affmap::Error also when the text is not JSON
  static Model from_json_string(const std::string& text);

 private:
  std::size_t closest_component(const Eigen::VectorXd& x, core::Label label,
                                std::size_t exclude) const;
  void refit(std::size_t k);
  bool keeps_moments() const;
  /// Ψ_c and the covariance rules of the classes whose Ψ_c moved after a
  /// sample of `label` joined moments_, and the density unit.
  void update_priors(core::Label label);
  void try_split_or_merge(std::size_t k);
  bool try_split(std::size_t k);
  bool try_merge(std::size_t k);
  void check_invariants() const;

  std::size_t dimension_;
  Options options_;
  std::vector<core::Feature> features_;
  std::vector<core::Label> labels_;
  std::vector<Component> components_;
  /// Moments of every sample, in order (only kept when keeps_moments()).
  SampleMoments moments_;
  PriorScale priors_[2];
  /// How every component's covariance is formed now, per class.
  CovarianceRule rules_[2];
  const CovarianceRule& rule(core::Label label) const { return rules_[core::to_int(label)]; }
  /// log_density_unit()
  double log_unit_ = 0.0;
  core::Rng rng_;
  Statistics statistics_;
};

}  // namespace affmap::engine::cmm
