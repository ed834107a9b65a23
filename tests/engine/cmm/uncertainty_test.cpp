#include "engine/cmm/uncertainty.h"

#include <cmath>

#include <gtest/gtest.h>

namespace affmap::engine::cmm {
namespace {

TEST(UncertaintyFunction, HandComputedValues) {
  EXPECT_DOUBLE_EQ(uncertainty_function(0.5), 1.0);
  EXPECT_DOUBLE_EQ(uncertainty_function(0.0), 0.0);
  EXPECT_NEAR(uncertainty_function(1.0), 2.0 * (1.0 - std::log(2.0)), 1e-15);  // 0.6137
  EXPECT_NEAR(uncertainty_function(0.25), 0.25 * (1.0 + std::log(4.0)), 1e-15);  // 0.5966
  EXPECT_NEAR(uncertainty_function(0.75), -1.5 * (std::log(1.5) - 1.0), 1e-15);  // 0.8918
}

TEST(UncertaintyFunction, PeaksAtOneHalfAndIsContinuous) {
  for (double x = 0.0; x <= 1.0; x += 0.01) EXPECT_LE(uncertainty_function(x), 1.0 + 1e-15);
  EXPECT_NEAR(uncertainty_function(0.5 - 1e-9), uncertainty_function(0.5), 1e-8);
}

TEST(Uncertainty, AppliesToTheMinorityClassSide) {
  // Effect is the minority: f(p). Otherwise f(1 − p).
  EXPECT_DOUBLE_EQ(uncertainty(0.9, true), uncertainty_function(0.9));
  EXPECT_DOUBLE_EQ(uncertainty(0.9, false), uncertainty_function(0.1));
  // A likely effect is more interesting than a likely non-effect when effects are rare.
  EXPECT_GT(uncertainty(0.95, true), uncertainty(0.05, true));
}

}  // namespace
}  // namespace affmap::engine::cmm
