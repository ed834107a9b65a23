#pragma once
/// @file
/// A multivariate normal estimated from samples, with its Cholesky factor
/// cached for fast, overflow-free log densities.

#include <Eigen/Core>

#include <cstddef>
#include <vector>

#include "engine/core/feature.h"

namespace affmap::engine::cmm {

/// How a covariance is formed from the scatter S = Σᵢ(xᵢ−μ)(xᵢ−μ)ᵀ of n
/// samples about their mean μ:
/// - paper (prior_count = 0): Σ = (S + c·I) / n, c = initial_variance;
/// - prior (prior_count = ν₀ > 0): Σ = (S + ν₀Ψ) / (n + ν₀), with the matrix
///   ν₀Ψ given (see covariance_prior.h).
struct CovarianceRule {
  double initial_variance = 0.01;
  double prior_count = 0.0;
  /// ν₀Ψ (prior only).
  Eigen::MatrixXd prior_scatter;

  static CovarianceRule paper(double initial_variance);
  /// @param psi Ψ, positive definite; @param nu0 ν₀ > 0
  static CovarianceRule prior(const Eigen::MatrixXd& psi, double nu0);
};

/// N(μ, Σ) in p dimensions. Σ is always positive definite.
class Gaussian {
 public:
  /// Estimates μ and Σ from the member features.
  ///
  /// μ is the sample mean; Σ = (Σᵢ(xᵢ−μ)(xᵢ−μ)ᵀ + c·I) / n, i.e. the unbiased
  /// sample covariance shrunk toward c·I with the weight of one sample: c·I
  /// for one sample, the sample covariance as n grows, positive definite
  /// always.
  ///
  /// @param members features (same dimension p), at least one
  /// @param initial_variance c > 0
  static Gaussian estimate(const std::vector<const core::Feature*>& members,
                           double initial_variance);

  /// Estimates μ (the sample mean) and Σ by a rule.
  /// @param members features (same dimension p), at least one
  static Gaussian estimate(const std::vector<const core::Feature*>& members,
                           const CovarianceRule& rule);

  /// The same samples' normal under another rule: what estimate() would give
  /// with that rule, bit for bit, without visiting the samples again.
  Gaussian reestimated(const CovarianceRule& rule) const;

  std::size_t dimension() const { return static_cast<std::size_t>(mean_.size()); }
  /// n, the samples it was estimated from.
  std::size_t count() const { return count_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  /// S = Σᵢ(xᵢ−μ)(xᵢ−μ)ᵀ
  const Eigen::MatrixXd& scatter() const { return scatter_; }
  const Eigen::MatrixXd& covariance() const { return covariance_; }
  /// log det Σ
  double log_determinant() const { return log_det_; }

  /// Squared Mahalanobis distances (x−μ)ᵀ Σ⁻¹ (x−μ) of m points.
  /// @param points_dim_major value k of point j at [k*m + j]
  /// @param m number of points
  /// @param d2 output, m values
  void mahalanobis_squared(const double* points_dim_major, std::size_t m, double* d2) const;

  /// Squared Mahalanobis distance of one point (same arithmetic as the batch).
  double mahalanobis_squared(const Eigen::VectorXd& x) const;

  /// log N(x; μ, Σ) from a squared Mahalanobis distance:
  /// −½ (p log 2π + log det Σ + d²).
  double log_density_from_d2(double d2) const;

 private:
  /// Σ from scatter_ and count_ by the rule, then its factor.
  void factorise(const CovarianceRule& rule);

  std::size_t count_ = 0;
  Eigen::VectorXd mean_;
  Eigen::MatrixXd scatter_;
  Eigen::MatrixXd covariance_;
  /// L⁻¹ where Σ = L Lᵀ, row-major so the kernel reads rows contiguously.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> whitening_;
  double log_det_ = 0.0;
};

}  // namespace affmap::engine::cmm
