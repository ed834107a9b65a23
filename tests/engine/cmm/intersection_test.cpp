#include "engine/cmm/intersection.h"

#include <cmath>

#include <boost/math/distributions/fisher_f.hpp>
#include <gtest/gtest.h>

#include "synthetic.h"

namespace affmap::engine::cmm {
namespace {

// Published upper quantiles of Fisher's F distribution (e.g. NIST/SEMATECH
// e-Handbook, tables of F(ν1, ν2) at the 5% and 1% levels).
TEST(IntersectionThreshold, MatchesPublishedFQuantiles) {
  // threshold = (n−1)p/(n−p) · (n+1)/n · F⁻¹_{1−α}(p, n−p)
  auto scale = [](double n, double p) { return (n - 1) * p / (n - p) * (n + 1) / n; };
  EXPECT_NEAR(intersection_threshold(11, 1, 0.05), scale(11, 1) * 4.9646, 1e-3);  // F.95(1,10)
  EXPECT_NEAR(intersection_threshold(15, 5, 0.05), scale(15, 5) * 3.3258, 1e-3);  // F.95(5,10)
  EXPECT_NEAR(intersection_threshold(22, 2, 0.01), scale(22, 2) * 5.8489, 1e-3);  // F.99(2,20)
  EXPECT_NEAR(intersection_threshold(8, 4, 0.5), scale(8, 4) * 1.0, 1e-12);       // median F(4,4)
}

TEST(IntersectionThreshold, LargerAlphaMeansASmallerEllipsoid) {
  EXPECT_LT(intersection_threshold(100, 48, 0.6), intersection_threshold(100, 48, 0.3));
}

TEST(MembershipProbability, IsTheFSurvivalFunctionAndMatchesTheTest) {
  // F(1, 2) = t²(2): P(F > f) = 1 − t/√(2 + t²) with t = √f (closed form).
  const double n = 3, p = 1;
  const double scale = (n - 1) * p / (n - p) * (n + 1) / n;
  for (double d2 : {0.0, 0.5, 2.0, 10.0}) {
    const double t = std::sqrt(d2 / scale);
    EXPECT_NEAR(membership_probability(3, 1, d2), 1.0 - t / std::sqrt(2.0 + t * t), 1e-12);
  }
  // c(ρ) ≥ α exactly when the test accepts ρ.
  const double threshold = intersection_threshold(60, 48, 0.6);
  EXPECT_NEAR(membership_probability(60, 48, threshold), 0.6, 1e-9);
  EXPECT_GT(membership_probability(60, 48, threshold * 0.99), 0.6);
  EXPECT_LT(membership_probability(60, 48, threshold * 1.01), 0.6);
  EXPECT_EQ(membership_probability(48, 48, 0.0), 0.0);  // n ≤ p: no confidence
}

TEST(MembershipProbability, EvenDimensionsMatchBoostsIncompleteBeta) {
  // The closed form used for even p against the general F distribution.
  for (std::size_t p : {2u, 4u, 48u}) {
    for (std::size_t n : {p + 1, p + 2, p + 7, 3 * p, 400 + p}) {
      const boost::math::fisher_f f(static_cast<double>(p), static_cast<double>(n - p));
      const double s = (n - 1.0) * p / (n - p) * (n + 1.0) / n;
      for (double d2 : {0.0, 0.1 * p, 0.5 * p, 1.0 * p, 2.0 * p, 5.0 * p, 50.0 * p}) {
        const double expected = boost::math::cdf(boost::math::complement(f, d2 / s));
        EXPECT_NEAR(membership_probability(n, p, d2), expected, 1e-12 + 1e-10 * expected)
            << "n " << n << " p " << p << " d2 " << d2;
      }
    }
  }
}

TEST(PriorPredictive, IsTheFDistributionWithThePriorsDegreesOfFreedom) {
  // d² = (ν₀+n)p(n+1)/(n·dof) · F,  F ~ F(p, dof),  dof = ν₀ + n − p + 1.
  for (std::size_t p : {3u, 48u}) {
    for (std::size_t n : {std::size_t{1}, p / 2, p + 1, 5 * p}) {
      const double nu0 = static_cast<double>(p);
      const Predictive law = prior_predictive(n, p, nu0);
      const double dof = nu0 + static_cast<double>(n) - static_cast<double>(p) + 1.0;
      EXPECT_EQ(law.dof, dof);
      EXPECT_NEAR(law.scale, (nu0 + n) * p * (n + 1.0) / (n * dof), 1e-9 * law.scale);
      const boost::math::fisher_f f(static_cast<double>(p), dof);
      for (double d2 : {0.0, 0.5 * p, 1.0 * p, 3.0 * p}) {
        const double expected = boost::math::cdf(boost::math::complement(f, d2 / law.scale));
        EXPECT_NEAR(membership_probability(law, p, d2), expected, 1e-12 + 1e-10 * expected);
      }
      const double threshold = intersection_threshold(law, p, 0.6);
      EXPECT_NEAR(membership_probability(law, p, threshold), 0.6, 1e-9);
    }
  }
  // The paper's predictive through the same functions.
  const Predictive paper = paper_predictive(60, 48);
  EXPECT_EQ(intersection_threshold(paper, 48, 0.6), intersection_threshold(60, 48, 0.6));
  EXPECT_EQ(membership_probability(paper, 48, 30.0), membership_probability(60, 48, 30.0));
}

TEST(Intersects, NeedsMoreSamplesThanDimensions) {
  std::vector<core::Feature> features;
  for (int i = 0; i < 3; ++i) features.push_back(testing::point({float(i), float(i % 2)}));
  const Component two_d = make_component(core::Label::effect, {0, 1}, features, 0.1);
  EXPECT_FALSE(intersects(two_d, two_d.gaussian.mean(), 0.6));  // n = p
  const Component three = make_component(core::Label::effect, {0, 1, 2}, features, 0.1);
  EXPECT_TRUE(intersects(three, three.gaussian.mean(), 0.6));
  EXPECT_FALSE(intersects(three, Eigen::Vector2d(100, 100), 0.6));
}

}  // namespace
}  // namespace affmap::engine::cmm
