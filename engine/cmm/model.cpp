#include "engine/cmm/model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "engine/cmm/intersection.h"
#include "engine/cmm/split.h"
#include "engine/cmm/uncertainty.h"
#include "engine/core/error.h"

namespace affmap::engine::cmm {
namespace {

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
constexpr double kMinusInf = -std::numeric_limits<double>::infinity();
/// Variance per dimension the data density unit standardises the features
/// to: the scale the paper's default c = 0.01 assumes (histogram features).
constexpr double kReferenceVariance = 0.01;

/// log(e^a + e^b), exact for −inf operands.
double log_add_exp(double a, double b) {
  if (a < b) std::swap(a, b);
  if (a == kMinusInf) return kMinusInf;
  return a + std::log1p(std::exp(b - a));
}

// The closest component of `label` to candidate k, measured in k's metric
// (the metric of the intersection test), other than k itself.
std::size_t closest_in_metric_of(const std::vector<Component>& components,
                                        std::size_t k, core::Label label) {
  std::size_t best = kNone;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < components.size(); ++j) {
    if (j == k || components[j].label != label) continue;
    const double d2 = components[k].gaussian.mahalanobis_squared(components[j].gaussian.mean());
    if (d2 < best_d2 || best == kNone) {
      best_d2 = d2;
      best = j;
    }
  }
  return best;
}

}  // namespace

Model::Model(std::size_t dimension, Options options)
    : dimension_(dimension), options_(options), moments_(dimension), rng_(options.seed) {
  if (dimension == 0) throw Error("cmm model dimension must be at least 1");
  options_.validate();
  rules_[0] = rules_[1] = CovarianceRule::paper(options_.initial_variance);
}

bool Model::keeps_moments() const {
  return options_.covariance == CovarianceEstimator::prior ||
         options_.density_unit == DensityUnit::data;
}

void Model::update_priors(core::Label label) {
  if (options_.covariance == CovarianceEstimator::prior) {
    const double nu0 = options_.prior_strength * static_cast<double>(dimension_);
    for (core::Label c : {core::Label::no_effect, core::Label::effect}) {
      PriorScale& prior = priors_[core::to_int(c)];
      // A class's own covariance moves with its own samples only; a borrowed
      // one with any sample.
      if (c != label && prior.source == PriorSource::own_class) continue;
      prior = class_prior_scale(moments_, c);
      rules_[core::to_int(c)] = CovarianceRule::prior(prior.psi, nu0);
    }
  }
  if (options_.density_unit == DensityUnit::data) {
    log_unit_ = 0.5 * static_cast<double>(dimension_) *
                std::log(mean_variance(moments_) / kReferenceVariance);
  }
}

std::optional<Predictive> Model::predictive(std::size_t n) const {
  if (n <= dimension_) return std::nullopt;
  if (options_.covariance == CovarianceEstimator::prior) {
    return prior_predictive(n, dimension_,
                            options_.prior_strength * static_cast<double>(dimension_));
  }
  return paper_predictive(n, dimension_);
}

Model Model::rebuild(std::size_t dimension, const Options& options,
                     const std::vector<core::Sample>& samples) {
  Model model(dimension, options);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    core::validate_feature(samples[i].feature, dimension, "sample " + std::to_string(i));
  }
  for (const core::Sample& sample : samples) model.add(sample.feature, sample.label);
  return model;
}

std::size_t Model::sample_count(core::Label label) const {
  return static_cast<std::size_t>(std::count(labels_.begin(), labels_.end(), label));
}

std::size_t Model::component_count(core::Label label) const {
  return static_cast<std::size_t>(std::count_if(
      components_.begin(), components_.end(), [&](const Component& c) { return c.label == label; }));
}

void Model::add(const core::Feature& feature, core::Label label) {
  core::validate_feature(feature, dimension_, "sample " + std::to_string(features_.size()));
  const std::size_t index = features_.size();
  features_.push_back(feature);
  labels_.push_back(label);

  std::size_t k = closest_component(feature.cast<double>(), label, kNone);
  if (keeps_moments()) {
    const PriorSource other_before = priors_[core::to_int(core::opposite(label))].source;
    moments_.add(feature, label);
    update_priors(label);
    if (options_.covariance == CovarianceEstimator::prior) {
      // Ψ of the sample's class moved (and the other's, if it was borrowed):
      // its components are re-estimated with it, k below with its new member.
      for (std::size_t j = 0; j < components_.size(); ++j) {
        Component& c = components_[j];
        const bool moved = c.label == label || other_before != PriorSource::own_class;
        if (j != k && moved) c.gaussian = c.gaussian.reestimated(rule(c.label));
      }
    }
  }
  if (k == kNone) {
    components_.push_back(make_component(label, {index}, features_, rule(label)));
    k = components_.size() - 1;
  } else {
    components_[k].members.push_back(index);
    refit(k);
  }
  try_split_or_merge(k);

  for (core::Label cls : {core::Label::effect, core::Label::no_effect}) {
    const std::size_t count = component_count(cls);
    if (count == 0) continue;
    std::size_t pick = rng_.uniform_index(count);
    for (std::size_t j = 0; j < components_.size(); ++j) {
      if (components_[j].label == cls && pick-- == 0) {
        try_split_or_merge(j);
        break;
      }
    }
  }
#ifndef NDEBUG
  check_invariants();
#endif
}

std::size_t Model::closest_component(const Eigen::VectorXd& x, core::Label label,
                                     std::size_t exclude) const {
  std::size_t best = kNone;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < components_.size(); ++j) {
    if (j == exclude || components_[j].label != label) continue;
    const double d2 = components_[j].gaussian.mahalanobis_squared(x);
    if (d2 < best_d2 || best == kNone) {
      best_d2 = d2;
      best = j;
    }
  }
  return best;
}

void Model::refit(std::size_t k) {
  Component& c = components_[k];
  c = make_component(c.label, std::move(c.members), features_, rule(c.label));
}

void Model::try_split_or_merge(std::size_t k) {
  if (!try_split(k)) try_merge(k);
}

bool Model::try_split(std::size_t k) {
  const Component& candidate = components_[k];
  if (candidate.size() <= dimension_) return false;
  if (component_count(candidate.label) >= static_cast<std::size_t>(options_.k_max)) return false;
  const std::size_t other = closest_in_metric_of(components_, k, core::opposite(candidate.label));
  if (other == kNone) return false;
  if (!intersects(candidate, components_[other].gaussian.mean(), options_.alpha,
                  predictive(candidate.size()))) {
    return false;
  }

  std::vector<const core::Feature*> points;
  points.reserve(candidate.size());
  for (std::size_t index : candidate.members) points.push_back(&features_[index]);
  const auto groups = split_by_nearest_neighbours(points);
  if (!groups) return false;

  auto members_at = [&](const std::vector<std::size_t>& positions) {
    std::vector<std::size_t> members;
    members.reserve(positions.size());
    for (std::size_t position : positions) members.push_back(candidate.members[position]);
    return members;
  };
  const core::Label label = candidate.label;
  Component first = make_component(label, members_at(groups->first), features_, rule(label));
  Component second = make_component(label, members_at(groups->second), features_, rule(label));
  components_[k] = std::move(first);
  components_.push_back(std::move(second));
  ++statistics_.splits;
  return true;
}

bool Model::try_merge(std::size_t k) {
  const Component& candidate = components_[k];
  if (candidate.size() <= dimension_) return false;
  const std::size_t other = closest_in_metric_of(components_, k, candidate.label);
  if (other == kNone) return false;
  if (!intersects(candidate, components_[other].gaussian.mean(), options_.alpha,
                  predictive(candidate.size()))) {
    return false;
  }

  std::vector<std::size_t> members = candidate.members;
  const auto& more = components_[other].members;
  members.insert(members.end(), more.begin(), more.end());
  components_[k] =
      make_component(candidate.label, std::move(members), features_, rule(candidate.label));
  components_.erase(components_.begin() + static_cast<std::ptrdiff_t>(other));
  ++statistics_.merges;
  return true;
}

void Model::check_invariants() const {
  std::vector<int> owners(features_.size(), 0);
  for (const Component& c : components_) {
    AFFMAP_CHECK(!c.members.empty());
    for (std::size_t index : c.members) {
      AFFMAP_CHECK(index < features_.size());
      AFFMAP_CHECK(labels_[index] == c.label);
      ++owners[index];
    }
  }
  for (int owner_count : owners) AFFMAP_CHECK(owner_count == 1);
  for (core::Label cls : {core::Label::effect, core::Label::no_effect}) {
    AFFMAP_CHECK(component_count(cls) <= static_cast<std::size_t>(options_.k_max));
  }
}

Scores Model::evaluate(const Eigen::MatrixXf& features) const {
  if (static_cast<std::size_t>(features.rows()) != dimension_) {
    throw Error("features have " + std::to_string(features.rows()) + " rows, the model expects " +
                std::to_string(dimension_));
  }
  if (!features.allFinite()) {
    for (Eigen::Index j = 0; j < features.cols(); ++j) {
      core::validate_feature(features.col(j), dimension_, "feature " + std::to_string(j));
    }
  }
  const auto m = static_cast<std::size_t>(features.cols());
  const auto mi = static_cast<Eigen::Index>(m);
  // m×p column-major = dimension-major, as the distance kernel reads it.
  const Eigen::MatrixXd points = features.cast<double>().transpose();

  // Per component: d² of every point, and the log of its weighted density.
  const std::size_t count = components_.size();
  const double class_size[2] = {static_cast<double>(sample_count(core::Label::no_effect)),
                                static_cast<double>(sample_count(core::Label::effect))};
  Eigen::MatrixXd d2(mi, static_cast<Eigen::Index>(count));
  Eigen::MatrixXd log_terms(mi, static_cast<Eigen::Index>(count));
  for (std::size_t k = 0; k < count; ++k) {
    const Component& c = components_[k];
    const auto ki = static_cast<Eigen::Index>(k);
    c.gaussian.mahalanobis_squared(points.data(), m, d2.col(ki).data());
    const double log_weight =
        std::log(static_cast<double>(c.size()) / class_size[core::to_int(c.label)]);
    for (Eigen::Index j = 0; j < mi; ++j) {
      log_terms(j, ki) = log_weight + c.gaussian.log_density_from_d2(d2(j, ki)) + log_unit_;
    }
  }
  // log Γ per class by log-sum-exp over its components, in component order.
  auto log_gamma = [&](Eigen::Index j, core::Label label) {
    double top = kMinusInf;
    for (std::size_t k = 0; k < count; ++k) {
      if (components_[k].label == label) top = std::max(top, log_terms(j, static_cast<Eigen::Index>(k)));
    }
    if (top == kMinusInf) return kMinusInf;
    double sum = 0.0;
    for (std::size_t k = 0; k < count; ++k) {
      if (components_[k].label == label) sum += std::exp(log_terms(j, static_cast<Eigen::Index>(k)) - top);
    }
    return top + std::log(sum);
  };

  std::vector<std::optional<Predictive>> laws;
  for (const Component& c : components_) laws.push_back(predictive(c.size()));
  const bool effect_is_minority = class_size[1] <= class_size[0];
  const double log2 = std::log(2.0);
  Scores scores;
  scores.probability.resize(mi);
  scores.confidence.resize(mi);
  scores.uncertainty.resize(mi);
  scores.choice_weight.resize(mi);
  for (Eigen::Index j = 0; j < mi; ++j) {
    const double ge = log_gamma(j, core::Label::effect), gn = log_gamma(j, core::Label::no_effect);
    const double log_num = log_add_exp(0.0, ge);
    const double log_den = log_add_exp(log_add_exp(log2, ge), gn);
    const double p = std::clamp(std::exp(log_num - log_den), 0.0, 1.0);
    double c = 0.0;  // membership in the closest component (least d²)
    if (count > 0) {
      Eigen::Index k = 0;
      d2.row(j).minCoeff(&k);
      const auto& law = laws[static_cast<std::size_t>(k)];
      c = law ? membership_probability(*law, dimension_, d2(j, k)) : 0.0;
    }
    const double u = cmm::uncertainty(p, effect_is_minority);
    scores.probability[j] = p;
    scores.confidence[j] = c;
    scores.uncertainty[j] = u;
    scores.choice_weight[j] = u * (1.0 - c);
  }
  return scores;
}

double Model::probability(const core::Feature& feature) const {
  core::validate_feature(feature, dimension_, "query");
  return evaluate(feature).probability[0];
}

double Model::confidence(const core::Feature& feature) const {
  core::validate_feature(feature, dimension_, "query");
  return evaluate(feature).confidence[0];
}

double Model::uncertainty(const core::Feature& feature) const {
  core::validate_feature(feature, dimension_, "query");
  return evaluate(feature).uncertainty[0];
}

double Model::choice_weight(const core::Feature& feature) const {
  core::validate_feature(feature, dimension_, "query");
  return evaluate(feature).choice_weight[0];
}

}  // namespace affmap::engine::cmm
