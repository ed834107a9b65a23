#pragma once
/// @file
/// The seed paper's statistical tests on a component: does a point fall in
/// its prediction ellipsoid, and with what membership probability.
///
/// For a component of n samples in p dimensions with mean μ and covariance
/// Σ, a new sample x of the same normal satisfies
///   T²(x) = (x−μ)ᵀ Σ⁻¹ (x−μ) · n(n−p) / ((n−1) p (n+1))  ~  F(p, n−p),
/// which is defined only when n > p. That is the posterior predictive of a
/// normal-inverse-Wishart model under a flat prior (Σ = S/(n−1)). Under the
/// prior estimator, Σ = (S + ν₀Ψ_c)/(n + ν₀), the same predictive has
/// ν₀ + n − p + 1 degrees of freedom instead of n − p:
///   (x−μ)ᵀ Σ⁻¹ (x−μ) · n(ν₀+n−p+1) / ((ν₀+n) p (n+1))  ~  F(p, ν₀+n−p+1).

#include <cstddef>
#include <optional>

#include <Eigen/Core>

#include "engine/cmm/component.h"

namespace affmap::engine::cmm {

/// The law of a new sample's squared Mahalanobis distance under a
/// component: d² = scale · F with F ~ F(p, dof).
struct Predictive {
  double scale = 1.0;
  double dof = 1.0;
};

/// The paper's: scale = (n−1)p(n+1) / ((n−p)n), dof = n − p.
/// @param n samples, > p
Predictive paper_predictive(std::size_t n, std::size_t p);

/// The prior estimator's: scale = (ν₀+n)p(n+1) / (n·dof), dof = ν₀ + n − p + 1.
/// @param n samples ≥ 1, with ν₀ + n − p + 1 > 0
Predictive prior_predictive(std::size_t n, std::size_t p, double nu0);

/// Right-hand side of the intersection test, scale · F⁻¹_{1−α}(p, dof),
/// where F⁻¹_{1−α} is the (1−α) quantile of Fisher's F distribution.
double intersection_threshold(const Predictive& predictive, std::size_t p, double alpha);

/// The paper's threshold,
///   ((n−1)p / (n−p)) · ((n+1)/n) · F⁻¹_{1−α}(p, n−p).
/// @param n samples of the component, > p
/// @param p dimension, ≥ 1
/// @param alpha level in (0, 1)
double intersection_threshold(std::size_t n, std::size_t p, double alpha);

/// True when `point` (another component's mean) lies in the candidate's
/// prediction ellipsoid at level alpha; always false without a predictive.
bool intersects(const Component& candidate, const Eigen::VectorXd& point, double alpha,
                const std::optional<Predictive>& predictive);

/// The paper's test: always false when n ≤ p.
bool intersects(const Component& candidate, const Eigen::VectorXd& point, double alpha);

/// Membership probability of a point at squared Mahalanobis distance d2:
/// the probability that a new sample of that component falls at least as
/// far, 1 − F_cdf(d2 / scale; p, dof). It is ≥ alpha exactly when the
/// intersection test accepts the point.
double membership_probability(const Predictive& predictive, std::size_t p, double d2);

/// The paper's membership for a component of n samples in p dimensions. A
/// component with n ≤ p samples cannot support that statement: 0.
double membership_probability(std::size_t n, std::size_t p, double d2);

}  // namespace affmap::engine::cmm
