#include "engine/cmm/gaussian.h"

#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "synthetic.h"

namespace affmap::engine::cmm {
namespace {

using testing::point;

TEST(Gaussian, OneSampleHasCovarianceCTimesIdentity) {
  const core::Feature x = point({1.0f, 2.0f, 3.0f});
  const Gaussian g = Gaussian::estimate({&x}, 0.25);
  EXPECT_TRUE(g.mean().isApprox(x.cast<double>()));
  EXPECT_TRUE(g.covariance().isApprox(0.25 * Eigen::MatrixXd::Identity(3, 3)));
  EXPECT_NEAR(g.log_determinant(), 3 * std::log(0.25), 1e-12);
  // d² of (x + (1,0,0)) = 1 / 0.25
  EXPECT_NEAR(g.mahalanobis_squared(Eigen::Vector3d(2, 2, 3)), 4.0, 1e-12);
}

TEST(Gaussian, SampleCovarianceShrunkTowardTheInitialVariance) {
  const core::Feature a = point({0, 0}), b = point({2, 0}), c = point({1, 3});
  const double var = 0.5;
  const Gaussian g = Gaussian::estimate({&a, &b, &c}, var);
  const Eigen::Vector2d mean(1.0, 1.0);
  EXPECT_TRUE(g.mean().isApprox(mean));
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const core::Feature* f : {&a, &b, &c}) {
    const Eigen::Vector2d d = f->cast<double>() - mean;
    scatter += d * d.transpose();
  }
  const Eigen::Matrix2d expected = (scatter + var * Eigen::Matrix2d::Identity()) / 3.0;
  EXPECT_TRUE(g.covariance().isApprox(expected, 1e-12));

  const Eigen::Vector2d x(3.0, -1.0);
  const double d2 = (x - mean).dot(expected.inverse() * (x - mean));
  EXPECT_NEAR(g.mahalanobis_squared(x), d2, 1e-10);
  const double log_density =
      -0.5 * (2 * std::log(2 * M_PI) + std::log(expected.determinant()) + d2);
  EXPECT_NEAR(g.log_density_from_d2(g.mahalanobis_squared(x)), log_density, 1e-10);
}

TEST(Gaussian, PriorRuleShrinksTheScatterTowardNu0Psi) {
  const core::Feature a = point({0, 0}), b = point({2, 0}), c = point({1, 3});
  Eigen::MatrixXd psi(2, 2);
  psi << 2.0, 0.5, 0.5, 1.0;
  const Gaussian g = Gaussian::estimate({&a, &b, &c}, CovarianceRule::prior(psi, 4.0));
  const Eigen::Vector2d mean(1.0, 1.0);
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const core::Feature* f : {&a, &b, &c}) {
    const Eigen::Vector2d d = f->cast<double>() - mean;
    scatter += d * d.transpose();
  }
  EXPECT_TRUE(g.mean().isApprox(mean));
  EXPECT_TRUE(g.scatter().isApprox(scatter, 1e-12));
  EXPECT_EQ(g.count(), 3u);
  EXPECT_TRUE(g.covariance().isApprox((scatter + 4.0 * psi) / 7.0, 1e-12));
  // One sample: ν₀Ψ/(1 + ν₀).
  const Gaussian one = Gaussian::estimate({&a}, CovarianceRule::prior(psi, 4.0));
  EXPECT_TRUE(one.covariance().isApprox(psi * 0.8, 1e-12));
}

TEST(Gaussian, ReestimatedEqualsAFreshEstimateBitForBit) {
  const std::size_t p = 48;
  const auto stream =
      testing::draw({{testing::random_mean(p, 7), 0.1f, core::Label::effect}}, 30, 8);
  std::vector<const core::Feature*> members;
  for (const auto& f : stream.features) members.push_back(&f);
  const Eigen::MatrixXd psi =
      0.02 * Eigen::MatrixXd::Identity(p, p) + 0.001 * Eigen::MatrixXd::Ones(p, p);
  const CovarianceRule before = CovarianceRule::prior(psi, 48.0);
  const CovarianceRule after = CovarianceRule::prior(1.5 * psi, 48.0);
  const Gaussian moved = Gaussian::estimate(members, before).reestimated(after);
  const Gaussian fresh = Gaussian::estimate(members, after);
  EXPECT_EQ(moved.covariance(), fresh.covariance());
  EXPECT_EQ(moved.log_determinant(), fresh.log_determinant());
  const Eigen::VectorXd x = stream.features[0].cast<double>() * 1.1;
  EXPECT_EQ(moved.mahalanobis_squared(x), fresh.mahalanobis_squared(x));
  // And the paper's rule through the same path.
  const Gaussian back = Gaussian::estimate(members, after).reestimated(CovarianceRule::paper(0.01));
  EXPECT_EQ(back.covariance(), Gaussian::estimate(members, 0.01).covariance());
}

TEST(Gaussian, BatchDistancesEqualSinglePointOnesBitForBit) {
  const std::size_t p = 48;
  const auto stream = testing::draw({{testing::random_mean(p, 1), 0.1f, core::Label::effect}}, 130, 2);
  std::vector<const core::Feature*> members;
  for (std::size_t i = 0; i < 60; ++i) members.push_back(&stream.features[i]);
  const Gaussian g = Gaussian::estimate(members, 0.01);

  const std::size_t m = 70;  // more than one block of the kernel
  Eigen::MatrixXd points(m, p);
  for (std::size_t j = 0; j < m; ++j) {
    points.row(static_cast<Eigen::Index>(j)) = stream.features[60 + j].cast<double>().transpose();
  }
  std::vector<double> d2(m);
  g.mahalanobis_squared(points.data(), m, d2.data());
  const Eigen::MatrixXd inverse = g.covariance().inverse();
  for (std::size_t j = 0; j < m; ++j) {
    const Eigen::VectorXd x = points.row(static_cast<Eigen::Index>(j)).transpose();
    EXPECT_EQ(d2[j], g.mahalanobis_squared(x));
    const Eigen::VectorXd diff = x - g.mean();
    EXPECT_NEAR(d2[j], diff.dot(inverse * diff), 1e-6 * d2[j]);
  }
}

}  // namespace
}  // namespace affmap::engine::cmm
