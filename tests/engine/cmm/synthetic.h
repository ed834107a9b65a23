#pragma once
// Seeded synthetic streams for the classifier's tests.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>

#include "engine/core/feature.h"
#include "engine/core/label.h"

namespace affmap::engine::cmm::testing {

struct Blob {
  Eigen::VectorXf mean;
  float stddev;
  core::Label label;
};

struct Stream {
  std::vector<core::Feature> features;
  std::vector<core::Label> labels;
};

/// n points, each from a blob drawn uniformly, isotropic normal noise.
inline Stream draw(const std::vector<Blob>& blobs, std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  std::uniform_int_distribution<std::size_t> pick(0, blobs.size() - 1);
  Stream s;
  for (std::size_t i = 0; i < n; ++i) {
    const Blob& b = blobs[pick(rng)];
    core::Feature f(b.mean.size());
    for (Eigen::Index d = 0; d < f.size(); ++d) f[d] = b.mean[d] + b.stddev * noise(rng);
    s.features.push_back(f);
    s.labels.push_back(b.label);
  }
  return s;
}

/// A random mean in [0, 1]^p.
inline Eigen::VectorXf random_mean(std::size_t p, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Eigen::VectorXf m(static_cast<Eigen::Index>(p));
  for (Eigen::Index d = 0; d < m.size(); ++d) m[d] = u(rng);
  return m;
}

inline Eigen::MatrixXf as_matrix(const std::vector<core::Feature>& features) {
  Eigen::MatrixXf m(features.front().size(), static_cast<Eigen::Index>(features.size()));
  for (std::size_t i = 0; i < features.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = features[i];
  return m;
}

inline core::Feature point(std::initializer_list<float> values) {
  core::Feature f(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (float v : values) f[i++] = v;
  return f;
}

/// Two classes, each a mixture of anisotropic Gaussian blobs around one
/// common centre, so that the classes overlap: blob means are
/// centre + between · z (z standard normal per coordinate), blob
/// covariances within² · R diag(λ) Rᵀ with one random rotation R shared by
/// the blobs and eigenvalues λ spread log-uniformly over a ratio
/// `anisotropy`, normalised to mean 1 (so `within` is the blobs' RMS
/// standard deviation per coordinate). The centre is uniform in [0.2, 0.8]^p.
struct MixtureSpec {
  std::size_t dimension = 48;
  int effect_blobs = 2;
  int no_effect_blobs = 3;
  double between = 0.04;
  double within = 0.1;
  double anisotropy = 30.0;
};

/// A drawn mixture: its blobs, and their exact densities for an oracle.
class Mixture {
 public:
  Mixture(const MixtureSpec& spec, unsigned seed) : spec_(spec), rng_(seed) {
    const auto p = static_cast<Eigen::Index>(spec.dimension);
    std::uniform_real_distribution<double> unit(0.2, 0.8);
    std::normal_distribution<double> normal(0.0, 1.0);
    Eigen::VectorXd centre(p);
    for (Eigen::Index d = 0; d < p; ++d) centre[d] = unit(rng_);
    Eigen::VectorXd spectrum(p);
    for (Eigen::Index d = 0; d < p; ++d) {
      const double t = p > 1 ? static_cast<double>(d) / static_cast<double>(p - 1) - 0.5 : 0.0;
      spectrum[d] = std::pow(spec.anisotropy, t);
    }
    spectrum *= static_cast<double>(p) / spectrum.sum();
    Eigen::MatrixXd g(p, p);
    for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = normal(rng_);
    const Eigen::MatrixXd r = Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
    for (int b = 0; b < spec.effect_blobs + spec.no_effect_blobs; ++b) {
      Blob blob;
      blob.label = b < spec.effect_blobs ? core::Label::effect : core::Label::no_effect;
      blob.mean = centre;
      for (Eigen::Index d = 0; d < p; ++d) blob.mean[d] += spec.between * normal(rng_);
      const Eigen::VectorXd deviations = spec.within * spectrum.cwiseSqrt();
      blob.root = r * deviations.asDiagonal();
      blob.precision_root = deviations.cwiseInverse().asDiagonal() * r.transpose();
      blob.log_det = 2.0 * deviations.array().log().sum();
      blobs_.push_back(std::move(blob));
    }
  }

  /// n samples, blobs drawn uniformly, each value multiplied by `scale`.
  Stream draw(std::size_t n, float scale = 1.0f) {
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_int_distribution<std::size_t> pick(0, blobs_.size() - 1);
    const auto p = static_cast<Eigen::Index>(spec_.dimension);
    Stream s;
    for (std::size_t i = 0; i < n; ++i) {
      const Blob& b = blobs_[pick(rng_)];
      Eigen::VectorXd z(p);
      for (Eigen::Index d = 0; d < p; ++d) z[d] = normal(rng_);
      s.features.push_back((b.mean + b.root * z).cast<float>() * scale);
      s.labels.push_back(b.label);
    }
    return s;
  }

  /// The Bayes classifier's answer for x (unscaled): true when the effect
  /// mixture's density is the larger.
  bool oracle_says_effect(const core::Feature& x) const {
    double log_class[2] = {-1e300, -1e300};
    for (const Blob& b : blobs_) {
      const Eigen::VectorXd z = b.precision_root * (x.cast<double>() - b.mean);
      const double l = -0.5 * (b.log_det + z.squaredNorm());
      double& acc = log_class[core::to_int(b.label)];
      acc = std::max(acc, l) + std::log1p(std::exp(-std::abs(acc - l)));
    }
    const double per_blob_e = -std::log(static_cast<double>(spec_.effect_blobs));
    const double per_blob_n = -std::log(static_cast<double>(spec_.no_effect_blobs));
    return log_class[1] + per_blob_e > log_class[0] + per_blob_n;
  }

 private:
  struct Blob {
    core::Label label;
    Eigen::VectorXd mean;
    Eigen::MatrixXd root;            // Σ^½ (R √Λ)
    Eigen::MatrixXd precision_root;  // Σ^-½
    double log_det;
  };
  MixtureSpec spec_;
  std::mt19937 rng_;
  std::vector<Blob> blobs_;
};

}  // namespace affmap::engine::cmm::testing
