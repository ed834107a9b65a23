#include "engine/cmm/gaussian.h"

#include <cmath>

#include <Eigen/Cholesky>

#include "engine/cmm/internal/mahalanobis_kernel.h"
#include "engine/core/error.h"

namespace affmap::engine::cmm {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

}  // namespace

Gaussian Gaussian::estimate(const std::vector<const core::Feature*>& members,
                            double initial_variance) {
  AFFMAP_CHECK(!members.empty());
  AFFMAP_CHECK(initial_variance > 0.0);
  const Eigen::Index p = members.front()->size();
  const auto n = static_cast<double>(members.size());

  Gaussian g;
  g.mean_ = Eigen::VectorXd::Zero(p);
  for (const core::Feature* x : members) {
    AFFMAP_CHECK(x->size() == p);
    g.mean_ += x->cast<double>();
  }
  g.mean_ /= n;

  Eigen::MatrixXd centred(p, static_cast<Eigen::Index>(members.size()));
  for (std::size_t i = 0; i < members.size(); ++i) {
    centred.col(static_cast<Eigen::Index>(i)) = members[i]->cast<double>() - g.mean_;
  }
  g.covariance_ = centred * centred.transpose();
  g.covariance_.diagonal().array() += initial_variance;
  g.covariance_ /= n;

  Eigen::LLT<Eigen::MatrixXd> llt(g.covariance_);
  // Σ is PD by construction; rounding can still defeat the factorisation
  // when c is tiny against the scatter. Add the least jitter that works.
  double jitter = initial_variance / n * 1e-9;
  while (llt.info() != Eigen::Success) {
    AFFMAP_CHECK_MSG(jitter < 1e300, "covariance cannot be factorised");
    g.covariance_.diagonal().array() += jitter;
    llt.compute(g.covariance_);
    jitter *= 10.0;
  }
  const Eigen::MatrixXd l = llt.matrixL();
  g.log_det_ = 2.0 * l.diagonal().array().log().sum();
  g.whitening_ = l.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(p, p));
  return g;
}

void Gaussian::mahalanobis_squared(const double* points_dim_major, std::size_t m,
                                   double* d2) const {
  internal::mahalanobis_squared(whitening_.data(), mean_.data(), points_dim_major, dimension(),
                                m, d2);
}

double Gaussian::mahalanobis_squared(const Eigen::VectorXd& x) const {
  AFFMAP_CHECK(static_cast<std::size_t>(x.size()) == dimension());
  double d2 = 0.0;
  mahalanobis_squared(x.data(), 1, &d2);
  return d2;
}

double Gaussian::log_density_from_d2(double d2) const {
  return -0.5 * (static_cast<double>(dimension()) * kLog2Pi + log_det_ + d2);
}

}  // namespace affmap::engine::cmm
