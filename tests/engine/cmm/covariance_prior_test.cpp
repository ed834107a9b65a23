#include "engine/cmm/covariance_prior.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "synthetic.h"

namespace affmap::engine::cmm {
namespace {

using core::Label;
using testing::point;

TEST(SampleMoments, WelfordEqualsTheTwoPassMeanAndScatter) {
  const testing::Stream s = testing::draw({{testing::random_mean(5, 1), 0.3f, Label::effect},
                                           {testing::random_mean(5, 2), 0.1f, Label::no_effect}},
                                          60, 3);
  SampleMoments moments(5);
  for (std::size_t i = 0; i < s.features.size(); ++i) moments.add(s.features[i], s.labels[i]);
  for (Label label : {Label::effect, Label::no_effect}) {
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(5);
    std::size_t n = 0;
    for (std::size_t i = 0; i < s.features.size(); ++i) {
      if (s.labels[i] != label) continue;
      mean += s.features[i].cast<double>();
      ++n;
    }
    mean /= static_cast<double>(n);
    Eigen::MatrixXd scatter = Eigen::MatrixXd::Zero(5, 5);
    for (std::size_t i = 0; i < s.features.size(); ++i) {
      if (s.labels[i] != label) continue;
      const Eigen::VectorXd d = s.features[i].cast<double>() - mean;
      scatter += d * d.transpose();
    }
    EXPECT_EQ(moments.of(label).count, n);
    EXPECT_TRUE(moments.of(label).mean.isApprox(mean, 1e-12));
    EXPECT_TRUE(moments.of(label).scatter.isApprox(scatter, 1e-10));
    EXPECT_EQ(moments.of(label).scatter, moments.of(label).scatter.transpose());
  }
  // Both classes: the scatter about the mean of all samples.
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(5);
  for (const auto& f : s.features) mean += f.cast<double>();
  mean /= static_cast<double>(s.features.size());
  Eigen::MatrixXd scatter = Eigen::MatrixXd::Zero(5, 5);
  for (const auto& f : s.features) {
    const Eigen::VectorXd d = f.cast<double>() - mean;
    scatter += d * d.transpose();
  }
  EXPECT_TRUE(moments.all().scatter.isApprox(scatter, 1e-10));
  EXPECT_NEAR(mean_variance(moments), scatter.trace() / (5.0 * 59.0), 1e-12);
}

TEST(OasShrink, MatchesTheFormulaByHand) {
  // Ŝ = diag(4, 1), d = 3, p = 2: tr = 5, tr(Ŝ²) = 17,
  // ρ = ((1 − 1)·17 + 25) / ((3 + 1 − 1)·(17 − 12.5)) = 25 / 13.5 → 1 (clipped).
  double rho = 0;
  Eigen::MatrixXd s = Eigen::Vector2d(4, 1).asDiagonal();
  Eigen::MatrixXd shrunk = oas_shrink(s, 3, &rho);
  EXPECT_EQ(rho, 1.0);
  EXPECT_TRUE(shrunk.isApprox(2.5 * Eigen::MatrixXd::Identity(2, 2)));
  // p = 4, Ŝ = diag(4, 1, 1, 1), d = 50: tr = 7, tr(Ŝ²) = 19,
  // ρ = (0.5·19 + 49) / (50.5·(19 − 12.25)) = 58.5 / 340.875.
  s = Eigen::Vector4d(4, 1, 1, 1).asDiagonal();
  shrunk = oas_shrink(s, 50, &rho);
  const double expected = 58.5 / 340.875;
  EXPECT_NEAR(rho, expected, 1e-15);
  EXPECT_NEAR(shrunk(0, 0), (1 - expected) * 4 + expected * 1.75, 1e-14);
  EXPECT_NEAR(shrunk(1, 1), (1 - expected) * 1 + expected * 1.75, 1e-14);
  EXPECT_NEAR(shrunk.trace(), 7.0, 1e-14);  // the target keeps the trace
  // Already isotropic: nothing to shrink, ρ = 1 by convention.
  oas_shrink(Eigen::MatrixXd::Identity(3, 3), 10, &rho);
  EXPECT_EQ(rho, 1.0);
}

TEST(ClassPriorScale, BorrowsUntilTheClassHasTwoDistinctSamples) {
  SampleMoments moments(2);
  EXPECT_EQ(class_prior_scale(moments, Label::effect).source, PriorSource::identity);
  EXPECT_EQ(class_prior_scale(moments, Label::effect).psi, Eigen::MatrixXd::Identity(2, 2));

  moments.add(point({3, 4}), Label::effect);  // about the origin: x xᵀ, tr 25, ρ = 1
  PriorScale prior = class_prior_scale(moments, Label::effect);
  EXPECT_EQ(prior.source, PriorSource::origin);
  EXPECT_EQ(prior.degrees_of_freedom, 1.0);
  EXPECT_TRUE(prior.psi.isApprox(12.5 * Eigen::MatrixXd::Identity(2, 2)));

  moments.add(point({1, 4}), Label::no_effect);  // about their mean (2, 4): tr 2, d = 1
  prior = class_prior_scale(moments, Label::effect);
  EXPECT_EQ(prior.source, PriorSource::all_samples);
  EXPECT_TRUE(prior.psi.isApprox(Eigen::MatrixXd::Identity(2, 2)));
  EXPECT_EQ(class_prior_scale(moments, Label::no_effect).source, PriorSource::all_samples);

  moments.add(point({3, 4}), Label::effect);  // two identical samples: still borrowed
  EXPECT_EQ(class_prior_scale(moments, Label::effect).source, PriorSource::all_samples);
  moments.add(point({3, 6}), Label::effect);
  prior = class_prior_scale(moments, Label::effect);
  EXPECT_EQ(prior.source, PriorSource::own_class);
  EXPECT_EQ(prior.degrees_of_freedom, 2.0);
  EXPECT_EQ(class_prior_scale(moments, Label::no_effect).source, PriorSource::all_samples);

  SampleMoments zeros(3);
  zeros.add(point({0, 0, 0}), Label::effect);
  EXPECT_EQ(class_prior_scale(zeros, Label::effect).source, PriorSource::identity);
  EXPECT_EQ(mean_variance(zeros), 1.0);
}

TEST(ClassPriorScale, IsWellConditionedWithFewerSamplesThanDimensions) {
  // 48-d, anisotropic data: the covariance of n ≤ 10 samples is singular,
  // its shrunk version is not.
  testing::Mixture mixture({}, 5);
  const testing::Stream s = mixture.draw(40);
  SampleMoments moments(48);
  for (std::size_t i = 0; i < s.features.size(); ++i) {
    moments.add(s.features[i], s.labels[i]);
    for (Label label : {Label::effect, Label::no_effect}) {
      const PriorScale prior = class_prior_scale(moments, label);
      const Eigen::VectorXd eig =
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(prior.psi).eigenvalues();
      ASSERT_GT(eig.minCoeff(), 0.0) << i;
      // λmin ≥ ρ·tr/p and λmax ≤ tr: at most p/ρ.
      EXPECT_LE(eig.maxCoeff() / eig.minCoeff(), 48.0 / prior.shrinkage * (1 + 1e-9)) << i;
    }
  }
}

TEST(ClassPriorScale, ScalesWithTheSquareOfTheFeatures) {
  testing::Mixture a({}, 7), b({}, 7);
  const testing::Stream s = a.draw(30), scaled = b.draw(30, 4.0f);  // a power of two: exact
  SampleMoments m1(48), m4(48);
  for (std::size_t i = 0; i < s.features.size(); ++i) {
    m1.add(s.features[i], s.labels[i]);
    m4.add(scaled.features[i], scaled.labels[i]);
  }
  for (Label label : {Label::effect, Label::no_effect}) {
    const PriorScale p1 = class_prior_scale(m1, label), p4 = class_prior_scale(m4, label);
    EXPECT_EQ(p1.shrinkage, p4.shrinkage);
    EXPECT_EQ(Eigen::MatrixXd(16.0 * p1.psi), p4.psi);
  }
  EXPECT_EQ(16.0 * mean_variance(m1), mean_variance(m4));
}

}  // namespace
}  // namespace affmap::engine::cmm
