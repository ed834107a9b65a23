#include "engine/cmm/covariance_prior.h"

#include <algorithm>

#include "engine/core/error.h"

namespace affmap::engine::cmm {
namespace {

// x xᵀ formed so that elements (i, j) and (j, i) are the same product.
Eigen::MatrixXd outer(const Eigen::VectorXd& x) {
  Eigen::MatrixXd o(x.size(), x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    for (Eigen::Index i = 0; i < x.size(); ++i) o(i, j) = x[i] * x[j];
  }
  return o;
}

// The scatter of moments about the origin: W + n·mean·meanᵀ.
Eigen::MatrixXd about_origin(const SampleMoments::Moments& m) {
  return m.scatter + static_cast<double>(m.count) * outer(m.mean);
}

}  // namespace

SampleMoments::SampleMoments(std::size_t dimension) : dimension_(dimension) {
  const auto p = static_cast<Eigen::Index>(dimension);
  for (Moments& m : classes_) {
    m.mean = Eigen::VectorXd::Zero(p);
    m.scatter = Eigen::MatrixXd::Zero(p, p);
  }
}

void SampleMoments::add(const core::Feature& feature, core::Label label) {
  AFFMAP_CHECK(static_cast<std::size_t>(feature.size()) == dimension_);
  Moments& m = classes_[core::to_int(label)];
  const Eigen::VectorXd x = feature.cast<double>();
  ++m.count;
  const auto n = static_cast<double>(m.count);
  const Eigen::VectorXd delta = x - m.mean;
  m.mean += delta / n;
  // Welford: scatter += (n−1)/n · δδᵀ with δ = x − the previous mean.
  m.scatter += ((n - 1.0) / n) * outer(delta);
}

SampleMoments::Moments SampleMoments::all() const {
  const Moments& a = classes_[0];
  const Moments& b = classes_[1];
  Moments m;
  m.count = a.count + b.count;
  m.scatter = a.scatter + b.scatter;
  if (m.count == 0) {
    m.mean = a.mean;
    return m;
  }
  const auto n = static_cast<double>(m.count);
  m.mean = (static_cast<double>(a.count) * a.mean + static_cast<double>(b.count) * b.mean) / n;
  // Between the classes: Σ_c n_c (mean_c − mean)(mean_c − mean)ᵀ.
  for (const Moments* c : {&a, &b}) {
    if (c->count > 0) m.scatter += static_cast<double>(c->count) * outer(c->mean - m.mean);
  }
  return m;
}

Eigen::MatrixXd oas_shrink(const Eigen::MatrixXd& covariance, double degrees_of_freedom,
                           double* shrinkage) {
  const auto p = static_cast<double>(covariance.rows());
  const double trace = covariance.trace();
  const double trace_sq = covariance.squaredNorm();  // tr(Ŝ²) of a symmetric Ŝ
  AFFMAP_CHECK(trace > 0.0 && degrees_of_freedom >= 1.0);
  const double numerator = (1.0 - 2.0 / p) * trace_sq + trace * trace;
  const double denominator = (degrees_of_freedom + 1.0 - 2.0 / p) * (trace_sq - trace * trace / p);
  // Ŝ already proportional to I (denominator 0 up to rounding): shrinking is moot.
  const double rho = denominator > 0.0 ? std::min(1.0, numerator / denominator) : 1.0;
  *shrinkage = rho;
  Eigen::MatrixXd shrunk = (1.0 - rho) * covariance;
  shrunk.diagonal().array() += rho * trace / p;
  return shrunk;
}

PriorScale class_prior_scale(const SampleMoments& moments, core::Label label) {
  PriorScale prior;
  auto use = [&](const Eigen::MatrixXd& scatter, double dof, PriorSource source) {
    if (dof < 1.0 || !(scatter.trace() > 0.0)) return false;
    prior.degrees_of_freedom = dof;
    prior.source = source;
    prior.psi = oas_shrink(scatter / dof, dof, &prior.shrinkage);
    return true;
  };
  const SampleMoments::Moments& own = moments.of(label);
  if (use(own.scatter, static_cast<double>(own.count) - 1.0, PriorSource::own_class)) return prior;
  const SampleMoments::Moments all = moments.all();
  const auto n = static_cast<double>(all.count);
  if (use(all.scatter, n - 1.0, PriorSource::all_samples)) return prior;
  if (use(about_origin(all), n, PriorSource::origin)) return prior;
  const auto p = static_cast<Eigen::Index>(moments.dimension());
  prior.psi = Eigen::MatrixXd::Identity(p, p);
  return prior;
}

double mean_variance(const SampleMoments& moments) {
  const SampleMoments::Moments all = moments.all();
  const auto p = static_cast<double>(moments.dimension());
  const auto n = static_cast<double>(all.count);
  const double about_mean = all.scatter.trace();
  if (n >= 2.0 && about_mean > 0.0) return about_mean / (p * (n - 1.0));
  const double about_zero = about_origin(all).trace();
  if (n >= 1.0 && about_zero > 0.0) return about_zero / (p * n);
  return 1.0;
}

}  // namespace affmap::engine::cmm
