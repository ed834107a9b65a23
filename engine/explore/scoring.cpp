#include "engine/explore/scoring.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "engine/core/error.h"
#include "engine/explore/choice.h"

namespace affmap::engine::explore {

ChoiceRule choice_rule(const AffordanceSpec& spec, const ExplorationOptions& exploration, bool bootstrap) {
  ChoiceRule rule;
  rule.strategy = exploration.strategy;
  rule.bootstrap = bootstrap;
  rule.bootstrap_choice = spec.bootstrap.choice;
  rule.coverage = exploration.coverage;
  rule.density = exploration.density;
  rule.novelty = exploration.novelty;
  return rule;
}

namespace {

/// ‖a_i − b_j‖² for every column i of a and j of b, from the norms:
/// ‖a − b‖² = ‖a‖² + ‖b‖² − 2 a·b.
Eigen::MatrixXd squared_distances(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd d2 = -2.0 * (a.transpose() * b);
  d2.colwise() += a.colwise().squaredNorm().transpose();
  d2.rowwise() += b.colwise().squaredNorm();
  return d2.cwiseMax(0.0);
}

/// The median of the distinct pairs' values of a symmetric matrix (1 when it is 0).
double median_pair(const Eigen::MatrixXd& d2) {
  const Eigen::Index n = d2.cols();
  std::vector<double> pairs;
  pairs.reserve(static_cast<std::size_t>(n * (n - 1) / 2));
  for (Eigen::Index j = 1; j < n; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) pairs.push_back(d2(i, j));
  }
  auto middle = pairs.begin() + static_cast<std::ptrdiff_t>(pairs.size() / 2);
  std::nth_element(pairs.begin(), middle, pairs.end());
  return *middle > 0.0 ? *middle : 1.0;
}

}  // namespace

Eigen::VectorXd feature_density(const Eigen::MatrixXf& features, const Eigen::VectorXd& weights) {
  const Eigen::Index n = features.cols();
  if (n < 2 || !(weights.sum() > 0.0)) return Eigen::VectorXd::Ones(n);
  const Eigen::MatrixXd f = features.cast<double>();
  const Eigen::MatrixXd d2 = squared_distances(f, f);
  const double h2 = median_pair(d2);
  const Eigen::VectorXd density = (-d2 / h2).array().exp().matrix() * weights / weights.sum();
  const double top = density.maxCoeff();
  return top > 0.0 ? Eigen::VectorXd(density / top) : Eigen::VectorXd::Ones(n);
}

Eigen::VectorXd feature_novelty(const Eigen::MatrixXf& features, const std::vector<core::Feature>& learnt) {
  const Eigen::Index n = features.cols();
  if (n < 2 || learnt.empty()) return Eigen::VectorXd::Ones(n);
  const Eigen::MatrixXd f = features.cast<double>();
  Eigen::MatrixXd seen(features.rows(), static_cast<Eigen::Index>(learnt.size()));
  for (std::size_t j = 0; j < learnt.size(); ++j) seen.col(static_cast<Eigen::Index>(j)) = learnt[j].cast<double>();
  const double h2 = median_pair(squared_distances(f, f));
  const Eigen::VectorXd closest = squared_distances(f, seen).rowwise().minCoeff();
  return (closest / h2).cwiseMin(1.0);
}

SceneScores score_scene(const Scene& scene, const cmm::Model& model, const std::vector<Requirement>& requirements,
                        const ChoiceRule& rule, const std::vector<Eigen::Vector3f>& visited) {
  const auto n = static_cast<Eigen::Index>(scene.size());
  SceneScores out;
  Eigen::VectorXd required = Eigen::VectorXd::Ones(n);
  for (const Requirement& r : requirements) {
    out.required.push_back(r.model.evaluate(scene.features).probability);
    required.array() *= out.required.back().array();
  }
  const cmm::Scores scores = model.evaluate(scene.features);
  out.relevance = scores.probability.cwiseProduct(required);
  if (rule.strategy == Strategy::random) {
    // A composite affordance's baseline draws among what its requirements
    // afford, as the CMM's choice is filtered: only the choice differs.
    out.choice_weights = requirements.empty() ? Eigen::VectorXd::Ones(n) : required;
  } else if (rule.bootstrap) {
    out.choice_weights = rule.bootstrap_choice == BootstrapChoice::uniform ? Eigen::VectorXd::Ones(n) : required;
    if (rule.novelty > 0.0) {
      out.choice_weights.array() *= feature_novelty(scene.features, model.features()).array().pow(rule.novelty);
    }
  } else {
    out.choice_weights = scores.choice_weight.cwiseProduct(required);
    if (rule.density > 0.0) {
      out.choice_weights.array() *= feature_density(scene.features, required).array().pow(rule.density);
    }
    if (rule.novelty > 0.0) {
      out.choice_weights.array() *= feature_novelty(scene.features, model.features()).array().pow(rule.novelty);
    }
    if (rule.coverage.on()) {
      std::vector<Eigen::Vector3f> centres;
      centres.reserve(scene.size());
      for (const core::Segment& s : scene.segmentation.segments) centres.push_back(s.centroid);
      out.choice_weights = covered(out.choice_weights, centres, visited, rule.coverage);
    }
  }
  return out;
}

namespace {

/// Whether the camera, at the origin of the cloud's frame, sees `s` edge-on:
/// the cosine between its normal and the ray to its centroid below `min_facing`.
bool seen_edge_on(const core::Segment& s, double min_facing) {
  const double ray = s.centroid.norm(), normal = s.normal.norm();
  return ray > 0.0 && normal > 0.0 &&
         std::abs(static_cast<double>(s.centroid.dot(s.normal))) < min_facing * ray * normal;
}

/// Whether `s` has a surface to act on: at least `min_points` valid points,
/// lying no further than `max_thickness` from their plane (each test off at 0).
bool has_surface(const core::Segment& s, const core::Cloud& cloud, double max_thickness, std::size_t min_points) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  std::size_t n = 0;
  for (std::uint32_t i : s.point_indices) {
    if (i >= cloud.size() || !cloud.points[i].valid()) continue;
    const Eigen::Vector3d p(cloud.points[i].x, cloud.points[i].y, cloud.points[i].z);
    mean += p;
    second += p * p.transpose();
    ++n;
  }
  if (n < min_points) return false;
  if (max_thickness > 0.0 && n >= 3) {
    mean /= static_cast<double>(n);
    const Eigen::Matrix3d covariance = second / static_cast<double>(n) - mean * mean.transpose();
    const double smallest =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance, Eigen::EigenvaluesOnly).eigenvalues()[0];
    return std::sqrt(std::max(smallest, 0.0)) <= max_thickness;
  }
  return true;
}

}  // namespace

std::vector<bool> surfaces(const Scene& scene, const ExplorationOptions& exploration) {
  std::vector<bool> all(scene.size(), true);
  const double max_thickness = exploration.max_thickness;
  const auto min_points = static_cast<std::size_t>(std::max(exploration.min_points, 0));
  const double min_facing = exploration.min_facing;
  const bool shape = max_thickness > 0.0 || min_points > 0;
  if (!shape && min_facing <= 0.0) return all;
  std::vector<bool> allowed(scene.size(), true);
  bool any = false;
  for (std::size_t k = 0; k < scene.size(); ++k) {
    const core::Segment& s = scene.segmentation.segments[k];
    allowed[k] = !(min_facing > 0.0 && seen_edge_on(s, min_facing)) &&
                 (!shape || has_surface(s, scene.observation.cloud, max_thickness, min_points));
    any = any || allowed[k];
  }
  return any ? allowed : all;
}

Eigen::VectorXd choice_distribution(const Eigen::VectorXd& weights, const std::vector<bool>& allowed) {
  Eigen::VectorXd d = weights;
  for (std::size_t i = 0; i < allowed.size(); ++i) {
    if (!allowed[i]) d[static_cast<Eigen::Index>(i)] = 0.0;
  }
  const double total = d.sum();
  if (total > 0.0) return d / total;
  // All weights zero: the draw is uniform over the allowed targets.
  for (std::size_t i = 0; i < allowed.size(); ++i) d[static_cast<Eigen::Index>(i)] = allowed[i];
  const double count = d.sum();
  return count > 0.0 ? Eigen::VectorXd(d / count) : d;
}

Scoring::Scoring(AffordanceSpec spec, ExplorationOptions exploration, cmm::Model model,
                 std::vector<Requirement> requirements, bool bootstrap, std::vector<Eigen::Vector3f> visited)
    : spec_(std::move(spec)),
      exploration_(exploration),
      model_(std::move(model)),
      requirements_(std::move(requirements)),
      visited_(std::move(visited)) {
  rule_ = choice_rule(spec_, exploration_, bootstrap);
}

Scoring::Maps Scoring::score(const Scene& scene) const {
  if (static_cast<std::size_t>(scene.features.rows()) != model_.dimension() ||
      static_cast<std::size_t>(scene.features.cols()) != scene.size()) {
    throw Error("the scene has " + std::to_string(scene.features.cols()) + " features of " +
                std::to_string(scene.features.rows()) + " values for " + std::to_string(scene.size()) +
                " segments; the model expects " + std::to_string(model_.dimension()) + " values");
  }
  SceneScores scores = score_scene(scene, model_, requirements_, rule_, visited_);
  Maps out;
  out.choice = choice_distribution(scores.choice_weights, surfaces(scene, exploration_));
  out.relevance = std::move(scores.relevance);
  out.required = std::move(scores.required);
  return out;
}

std::size_t Scoring::samples() const { return model_.sample_count(); }

}  // namespace affmap::engine::explore
