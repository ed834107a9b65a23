#pragma once
// Seeded synthetic streams for the classifier's tests.

#include <random>
#include <vector>

#include <Eigen/Core>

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

}  // namespace affmap::engine::cmm::testing
