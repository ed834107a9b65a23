#include "engine/cmm/intersection.h"

#include <algorithm>
#include <cmath>

#include <boost/math/distributions/fisher_f.hpp>

#include "engine/core/error.h"

namespace affmap::engine::cmm {

Predictive paper_predictive(std::size_t n, std::size_t p) {
  AFFMAP_CHECK(p >= 1 && n > p);
  const auto dn = static_cast<double>(n);
  const auto dp = static_cast<double>(p);
  // (n−1)p(n+1) / ((n−p) n), in the order the paper's code has always used.
  return {(dn - 1.0) * dp / (dn - dp) * ((dn + 1.0) / dn), dn - dp};
}

Predictive prior_predictive(std::size_t n, std::size_t p, double nu0) {
  AFFMAP_CHECK(p >= 1 && n >= 1 && nu0 > 0.0);
  const auto dn = static_cast<double>(n);
  const auto dp = static_cast<double>(p);
  const double dof = nu0 + dn - dp + 1.0;
  AFFMAP_CHECK(dof > 0.0);
  return {(nu0 + dn) * dp / dof * ((dn + 1.0) / dn), dof};
}

double intersection_threshold(const Predictive& predictive, std::size_t p, double alpha) {
  AFFMAP_CHECK(p >= 1 && predictive.dof > 0.0);
  AFFMAP_CHECK(alpha > 0.0 && alpha < 1.0);
  const boost::math::fisher_f f(static_cast<double>(p), predictive.dof);
  return predictive.scale * boost::math::quantile(f, 1.0 - alpha);
}

double intersection_threshold(std::size_t n, std::size_t p, double alpha) {
  return intersection_threshold(paper_predictive(n, p), p, alpha);
}

bool intersects(const Component& candidate, const Eigen::VectorXd& point, double alpha,
                const std::optional<Predictive>& predictive) {
  if (!predictive) return false;
  const std::size_t p = candidate.gaussian.dimension();
  return candidate.gaussian.mahalanobis_squared(point) <=
         intersection_threshold(*predictive, p, alpha);
}

bool intersects(const Component& candidate, const Eigen::VectorXd& point, double alpha) {
  const std::size_t n = candidate.size();
  const std::size_t p = candidate.gaussian.dimension();
  if (n <= p) return false;
  return intersects(candidate, point, alpha, paper_predictive(n, p));
}

double membership_probability(const Predictive& predictive, std::size_t p, double d2) {
  const double f = d2 / predictive.scale;
  if (p % 2 != 0) {
    const boost::math::fisher_f dist(static_cast<double>(p), predictive.dof);
    return boost::math::cdf(boost::math::complement(dist, f));
  }
  // p even: with y = p f / (p f + dof), a = p/2 (an integer), b = dof/2,
  //   P(F > f) = P(Beta(a, b) > y) = (1−y)^b Σ_{j<a} (b)_j / j! · y^j,
  // a finite sum ((b)_j the rising factorial), exact to rounding and ~30×
  // cheaper than the general incomplete beta. 1−y is formed without
  // cancellation; when (1−y)^b underflows the probability is below e^−670.
  const double dp = static_cast<double>(p), rest = predictive.dof;
  const double denominator = dp * f + rest;
  const double y = dp * f / denominator;
  const double b = rest / 2.0;
  double term = std::exp(b * (std::log(rest) - std::log(denominator)));
  double sum = term;
  for (std::size_t j = 0; j + 1 < p / 2; ++j) {
    term *= (b + static_cast<double>(j)) / static_cast<double>(j + 1) * y;
    sum += term;
  }
  return std::min(sum, 1.0);
}

double membership_probability(std::size_t n, std::size_t p, double d2) {
  if (n <= p) return 0.0;
  return membership_probability(paper_predictive(n, p), p, d2);
}

}  // namespace affmap::engine::cmm
