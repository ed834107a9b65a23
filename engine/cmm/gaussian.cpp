#include "engine/cmm/gaussian.h"

#include <cmath>

#include <Eigen/Cholesky>

#include "engine/cmm/internal/mahalanobis_kernel.h"
#include "engine/core/error.h"

namespace affmap::engine::cmm {
namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

}  // namespace

CovarianceRule CovarianceRule::paper(double initial_variance) {
  AFFMAP_CHECK(initial_variance > 0.0);
  CovarianceRule rule;
  rule.initial_variance = initial_variance;
  return rule;
}

CovarianceRule CovarianceRule::prior(const Eigen::MatrixXd& psi, double nu0) {
  AFFMAP_CHECK(nu0 > 0.0 && psi.rows() == psi.cols());
  CovarianceRule rule;
  rule.prior_count = nu0;
  rule.prior_scatter = nu0 * psi;
  return rule;
}

Gaussian Gaussian::estimate(const std::vector<const core::Feature*>& members,
                            double initial_variance) {
  return estimate(members, CovarianceRule::paper(initial_variance));
}

Gaussian Gaussian::estimate(const std::vector<const core::Feature*>& members,
                            const CovarianceRule& rule) {
  AFFMAP_CHECK(!members.empty());
  const Eigen::Index p = members.front()->size();
  const auto n = static_cast<double>(members.size());

  Gaussian g;
  g.count_ = members.size();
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
  g.scatter_ = centred * centred.transpose();
  g.factorise(rule);
  return g;
}

Gaussian Gaussian::reestimated(const CovarianceRule& rule) const {
  Gaussian g;
  g.count_ = count_;
  g.mean_ = mean_;
  g.scatter_ = scatter_;
  g.factorise(rule);
  return g;
}

void Gaussian::factorise(const CovarianceRule& rule) {
  const Eigen::Index p = mean_.size();
  const auto n = static_cast<double>(count_);
  double jitter = 0.0;
  if (rule.prior_count > 0.0) {
    AFFMAP_CHECK(rule.prior_scatter.rows() == p && rule.prior_scatter.cols() == p);
    covariance_ = scatter_ + rule.prior_scatter;
    covariance_ /= n + rule.prior_count;
    jitter = covariance_.trace() / static_cast<double>(p) * 1e-12;
  } else {
    AFFMAP_CHECK(rule.initial_variance > 0.0);
    covariance_ = scatter_;
    covariance_.diagonal().array() += rule.initial_variance;
    covariance_ /= n;
    jitter = rule.initial_variance / n * 1e-9;
  }

  Eigen::LLT<Eigen::MatrixXd> llt(covariance_);
  // Σ is PD by construction; rounding can still defeat the factorisation
  // when the added term is tiny against the scatter. Add the least jitter
  // that works.
  while (llt.info() != Eigen::Success) {
    AFFMAP_CHECK_MSG(jitter < 1e300, "covariance cannot be factorised");
    covariance_.diagonal().array() += jitter;
    llt.compute(covariance_);
    jitter *= 10.0;
  }
  const Eigen::MatrixXd l = llt.matrixL();
  log_det_ = 2.0 * l.diagonal().array().log().sum();
  whitening_ = l.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(p, p));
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
