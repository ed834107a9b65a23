#include "engine/explore/choice.h"

#include <gtest/gtest.h>

namespace affmap::engine::explore {
namespace {

TEST(Roulette, FrequenciesFollowTheWeights) {
  core::Rng rng(11);
  Eigen::VectorXd w(4);
  w << 1.0, 3.0, 0.0, 6.0;
  const std::vector<bool> allowed(4, true);
  int counts[4] = {0, 0, 0, 0};
  const int n = 20000;
  for (int i = 0; i < n; ++i) ++counts[*roulette(w, allowed, rng)];
  EXPECT_NEAR(counts[0] / double(n), 0.1, 0.01);
  EXPECT_NEAR(counts[1] / double(n), 0.3, 0.015);
  EXPECT_EQ(counts[2], 0);
  EXPECT_NEAR(counts[3] / double(n), 0.6, 0.015);
}

TEST(Roulette, ExcludedEntriesAreNeverChosen) {
  core::Rng rng(12);
  Eigen::VectorXd w = Eigen::VectorXd::Ones(5);
  std::vector<bool> allowed = {true, false, true, false, true};
  for (int i = 0; i < 1000; ++i) {
    const auto pick = *roulette(w, allowed, rng);
    EXPECT_TRUE(allowed[pick]);
  }
  allowed.assign(5, false);
  EXPECT_FALSE(roulette(w, allowed, rng));
  EXPECT_FALSE(uniform_choice(allowed, rng));
}

TEST(Roulette, AllZeroWeightsFallBackToUniform) {
  core::Rng rng(13);
  const Eigen::VectorXd w = Eigen::VectorXd::Zero(3);
  const std::vector<bool> allowed = {true, true, false};
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 3000; ++i) ++counts[*roulette(w, allowed, rng)];
  EXPECT_GT(counts[0], 1300);
  EXPECT_GT(counts[1], 1300);
  EXPECT_EQ(counts[2], 0);
}

TEST(Roulette, SameSeedSameChoices) {
  core::Rng a(5), b(5);
  Eigen::VectorXd w = Eigen::VectorXd::LinSpaced(10, 0.1, 1.0);
  const std::vector<bool> allowed(10, true);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(*roulette(w, allowed, a), *roulette(w, allowed, b));
}

}  // namespace
}  // namespace affmap::engine::explore
