#pragma once
/// @file
/// The prior scales Ψ_c of the "prior" covariance estimator, estimated from
/// every sample the model has seen.
///
/// Why. With n < p samples a component's own scatter S has rank n − 1: it
/// says nothing about the p − n + 1 directions it has not seen. The seed
/// paper fills them with c·I/n, a variance the user must guess in squared
/// feature units; when it is too small every unseen direction is far
/// tighter than the data, held-out points are "impossibly far" from every
/// component and the classification becomes a lottery; when it is too large
/// the classes blur. The prior estimator fills them instead with what the
/// data already says about the spread of the component's class:
///
///   Σ_k = (S_k + ν₀·Ψ_c) / (n_k + ν₀),      ν₀ = prior_strength · p,
///
/// the posterior estimate of a normal-inverse-Wishart model with a flat prior
/// on the mean and the scale matrix ν₀Ψ_c (the form of regularised
/// discriminant analysis: covariances shrunk toward a wider, better-estimated
/// one). ν₀ is a count of samples, not a variance: a component of n = ν₀
/// samples is half its own scatter and half the prior; the default ν₀ = p
/// hands over to the component's own scatter when it has as many samples as
/// dimensions, which is where the intersection test starts to apply.
///
/// Ψ_c is the covariance of all samples of class c seen so far, shrunk toward
/// a multiple of the identity by the Oracle-Approximating Shrinkage of Chen,
/// Wiesel, Eldar and Hero (IEEE Trans. Signal Process. 58(10), 2010, eq. 23):
/// with Ŝ = W_c / d (W_c the class's scatter about its mean, d = n_c − 1),
///
///   ρ = min(1, ((1 − 2/p)·tr(Ŝ²) + tr²(Ŝ)) / ((d + 1 − 2/p)·(tr(Ŝ²) − tr²(Ŝ)/p))),
///   Ψ_c = (1 − ρ)·Ŝ + ρ·(tr(Ŝ)/p)·I,
///
/// so Ψ_c is positive definite and well conditioned even when n_c < p (ρ → 1
/// as the estimate gets poorer; its eigenvalues are at least ρ·tr(Ŝ)/p > 0).
/// Per class, because classes differ in spread: on the mOSD supervoxels the
/// objects vary 10–100 times more than the table in most dimensions, and a
/// covariance pooled over both classes (dominated by the majority) makes the
/// minority's components far too tight — measured in the README, it loses to
/// the paper's estimator there, while the per-class prior beats it. The
/// class's covariance includes the spread between its components, so Ψ_c is
/// wider than a typical component: a prior that errs on the side of caution.
/// It does not depend on how the class is cut into components (splits and
/// merges never move it), and it is a running sum over the samples in order
/// (Welford): one O(p²) update per sample.
///
/// A class with fewer than two samples (or only identical ones) has no
/// covariance of its own: it borrows the covariance of all samples about
/// their mean (d = N − 1: its one sample's distance to the others counts),
/// then the second moment about the origin (d = N, a single sample), then I
/// (only zeros seen).
///
/// Scale: multiplying every feature by s multiplies every W, Ŝ and Ψ_c by s²
/// and leaves ρ unchanged, so Σ_k scales by s² and every Mahalanobis distance,
/// test and decision is unchanged (bit for bit when s is a power of two).

#include <cstddef>

#include <Eigen/Core>

#include "engine/core/feature.h"
#include "engine/core/label.h"

namespace affmap::engine::cmm {

/// Per-class count, mean and scatter of every sample added, by Welford's
/// update in the order they were added (replaying the samples in order gives
/// the same bits).
class SampleMoments {
 public:
  explicit SampleMoments(std::size_t dimension);

  /// Adds one sample of a class.
  void add(const core::Feature& feature, core::Label label);

  std::size_t dimension() const { return dimension_; }
  /// Samples added, both classes.
  std::size_t count() const { return classes_[0].count + classes_[1].count; }

  struct Moments {
    std::size_t count = 0;
    Eigen::VectorXd mean;
    /// Σᵢ(xᵢ − mean)(xᵢ − mean)ᵀ
    Eigen::MatrixXd scatter;
  };
  const Moments& of(core::Label label) const { return classes_[core::to_int(label)]; }
  /// Both classes together (scatter about the mean of all samples).
  Moments all() const;

 private:
  std::size_t dimension_;
  Moments classes_[2];
};

/// Where a prior scale came from.
enum class PriorSource {
  own_class,    ///< the class's own samples
  all_samples,  ///< every sample, about their mean
  origin,       ///< every sample, about the origin
  identity,     ///< nothing but zeros seen: I
};

/// Ψ and how it was obtained.
struct PriorScale {
  /// Ψ, positive definite.
  Eigen::MatrixXd psi;
  /// ρ, the weight of the isotropic target, in [0, 1].
  double shrinkage = 1.0;
  /// d, the degrees of freedom of the covariance that was shrunk (0 for I).
  double degrees_of_freedom = 0.0;
  PriorSource source = PriorSource::identity;
};

/// Ψ_c for the components of a class (see the file comment).
PriorScale class_prior_scale(const SampleMoments& moments, core::Label label);

/// The mean variance per dimension of all samples about their mean,
/// tr(W)/(p·(N − 1)), with the same fallbacks as class_prior_scale (about
/// the origin, then 1): the features' overall scale, squared.
double mean_variance(const SampleMoments& moments);

/// Oracle-Approximating Shrinkage of a covariance estimated with d degrees
/// of freedom toward (tr/p)·I.
/// @param covariance symmetric positive semi-definite, trace > 0
/// @param degrees_of_freedom d ≥ 1
/// @param shrinkage set to ρ
Eigen::MatrixXd oas_shrink(const Eigen::MatrixXd& covariance, double degrees_of_freedom,
                           double* shrinkage);

}  // namespace affmap::engine::cmm
