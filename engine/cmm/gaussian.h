#pragma once
/// @file
/// A multivariate normal estimated from samples, with its Cholesky factor
/// cached for fast, overflow-free log densities.

#include <Eigen/Core>

#include <cstddef>
#include <vector>

#include "engine/core/feature.h"

namespace affmap::engine::cmm {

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

  std::size_t dimension() const { return static_cast<std::size_t>(mean_.size()); }
  const Eigen::VectorXd& mean() const { return mean_; }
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
  Eigen::VectorXd mean_;
  Eigen::MatrixXd covariance_;
  /// L⁻¹ where Σ = L Lᵀ, row-major so the kernel reads rows contiguously.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> whitening_;
  double log_det_ = 0.0;
};

}  // namespace affmap::engine::cmm
