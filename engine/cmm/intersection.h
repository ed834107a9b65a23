#pragma once
/// @file
/// The seed paper's statistical tests on a component: does a point fall in
/// its prediction ellipsoid, and with what membership probability.
///
/// For a component of n samples in p dimensions with mean μ and covariance
/// Σ, a new sample x of the same normal satisfies
///   T²(x) = (x−μ)ᵀ Σ⁻¹ (x−μ) · n(n−p) / ((n−1) p (n+1))  ~  F(p, n−p),
/// which is defined only when n > p.

#include <cstddef>

#include <Eigen/Core>

#include "engine/cmm/component.h"

namespace affmap::engine::cmm {

/// Right-hand side of the intersection test,
///   ((n−1)p / (n−p)) · ((n+1)/n) · F⁻¹_{1−α}(p, n−p),
/// where F⁻¹_{1−α} is the (1−α) quantile of Fisher's F distribution.
/// @param n samples of the component, > p
/// @param p dimension, ≥ 1
/// @param alpha level in (0, 1)
double intersection_threshold(std::size_t n, std::size_t p, double alpha);

/// True when `point` (another component's mean) lies in the candidate's
/// prediction ellipsoid at level alpha. Always false when n ≤ p.
bool intersects(const Component& candidate, const Eigen::VectorXd& point, double alpha);

/// Membership probability of a point at squared Mahalanobis distance d2 from
/// a component of n samples in p dimensions: the probability that a new
/// sample of that component falls at least as far, 1 − F_cdf(T²; p, n−p).
/// It is ≥ alpha exactly when the intersection test accepts the point. A
/// component with n ≤ p samples cannot support that statement: 0.
double membership_probability(std::size_t n, std::size_t p, double d2);

}  // namespace affmap::engine::cmm
