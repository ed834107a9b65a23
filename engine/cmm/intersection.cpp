#include "engine/cmm/intersection.h"

#include <algorithm>
#include <cmath>

#include <boost/math/distributions/fisher_f.hpp>

#include "engine/core/error.h"

namespace affmap::engine::cmm {
namespace {

// (n−1)p(n+1) / ((n−p) n): converts between d² and the F statistic.
double scale(std::size_t n, std::size_t p) {
  const auto dn = static_cast<double>(n);
  const auto dp = static_cast<double>(p);
  return (dn - 1.0) * dp / (dn - dp) * ((dn + 1.0) / dn);
}

}  // namespace

double intersection_threshold(std::size_t n, std::size_t p, double alpha) {
  AFFMAP_CHECK(p >= 1 && n > p);
  AFFMAP_CHECK(alpha > 0.0 && alpha < 1.0);
  const boost::math::fisher_f f(static_cast<double>(p), static_cast<double>(n - p));
  return scale(n, p) * boost::math::quantile(f, 1.0 - alpha);
}

bool intersects(const Component& candidate, const Eigen::VectorXd& point, double alpha) {
  const std::size_t n = candidate.size();
  const std::size_t p = candidate.gaussian.dimension();
  if (n <= p) return false;
  return candidate.gaussian.mahalanobis_squared(point) <= intersection_threshold(n, p, alpha);
}

double membership_probability(std::size_t n, std::size_t p, double d2) {
  if (n <= p) return 0.0;
  const double f = d2 / scale(n, p);
  if (p % 2 != 0) {
    const boost::math::fisher_f dist(static_cast<double>(p), static_cast<double>(n - p));
    return boost::math::cdf(boost::math::complement(dist, f));
  }
  // p even: with y = p f / (p f + (n−p)), a = p/2 (an integer), b = (n−p)/2,
  //   P(F > f) = P(Beta(a, b) > y) = (1−y)^b Σ_{j<a} (b)_j / j! · y^j,
  // a finite sum ((b)_j the rising factorial), exact to rounding and ~30×
  // cheaper than the general incomplete beta. 1−y is formed without
  // cancellation; when (1−y)^b underflows the probability is below e^−670.
  const double dp = static_cast<double>(p), rest = static_cast<double>(n - p);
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

}  // namespace affmap::engine::cmm
