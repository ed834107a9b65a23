#include "engine/explore/choice.h"

#include <cmath>

#include "engine/core/error.h"

namespace affmap::engine::explore {

std::optional<std::size_t> uniform_choice(const std::vector<bool>& allowed, core::Rng& rng) {
  std::size_t count = 0;
  for (bool a : allowed) count += a ? 1 : 0;
  if (count == 0) return std::nullopt;
  std::size_t pick = rng.uniform_index(count);
  for (std::size_t i = 0; i < allowed.size(); ++i) {
    if (allowed[i] && pick-- == 0) return i;
  }
  AFFMAP_CHECK(false);
  return std::nullopt;
}

Eigen::VectorXd covered(const Eigen::VectorXd& weights, const std::vector<Eigen::Vector3f>& centres,
                        const std::vector<Eigen::Vector3f>& visited, const Coverage& coverage) {
  AFFMAP_CHECK(static_cast<std::size_t>(weights.size()) == centres.size());
  Eigen::VectorXd out = weights;
  if (!coverage.on() || weights.size() == 0) return out;
  const double floor = coverage.floor * weights.mean();
  const double r2 = coverage.radius * coverage.radius;
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    int near = 0;
    for (const Eigen::Vector3f& v : visited) near += (v - centres[static_cast<std::size_t>(i)]).squaredNorm() <= r2 ? 1 : 0;
    out[i] = (weights[i] + floor) * std::exp(-near / coverage.visits);
  }
  return out;
}

std::optional<std::size_t> roulette(const Eigen::VectorXd& weights, const std::vector<bool>& allowed,
                                    core::Rng& rng) {
  AFFMAP_CHECK(static_cast<std::size_t>(weights.size()) == allowed.size());
  double total = 0.0;
  std::size_t last = allowed.size();
  for (std::size_t i = 0; i < allowed.size(); ++i) {
    const double w = weights[static_cast<Eigen::Index>(i)];
    AFFMAP_CHECK(w >= 0.0 && std::isfinite(w));
    if (allowed[i] && w > 0.0) {
      total += w;
      last = i;
    }
  }
  if (total <= 0.0) return uniform_choice(allowed, rng);
  const double target = rng.uniform_real() * total;
  double cumulative = 0.0;
  for (std::size_t i = 0; i < allowed.size(); ++i) {
    const double w = weights[static_cast<Eigen::Index>(i)];
    if (!allowed[i] || w <= 0.0) continue;
    cumulative += w;
    if (target < cumulative) return i;
  }
  return last;  // rounding: the draw fell at the very end
}

}  // namespace affmap::engine::explore
