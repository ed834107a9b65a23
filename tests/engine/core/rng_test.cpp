#include "engine/core/rng.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace affmap::core {
namespace {

TEST(Rng, UniformIndexStaysInBoundsAndCoversThem) {
  Rng rng(7);
  int seen[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 5000; ++i) {
    const auto v = rng.uniform_index(5);
    ASSERT_LT(v, 5u);
    ++seen[v];
  }
  for (int count : seen) EXPECT_GT(count, 800);  // ~1000 each
  EXPECT_EQ(rng.uniform_index(1), 0u);
}

TEST(Rng, UniformRealIsInTheUnitInterval) {
  Rng rng(3);
  double sum = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const double u = rng.uniform_real();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / 10000, 0.5, 0.02);
}

TEST(Rng, StateRoundTripContinuesTheSameSequence) {
  Rng a(42);
  for (int i = 0; i < 10; ++i) a.uniform_index(1000);
  Rng b(0);
  b.set_state(a.state());
  EXPECT_TRUE(a == b);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.uniform_index(97), b.uniform_index(97));
}

TEST(Rng, GarbageStateIsRejectedAndStateKept) {
  Rng a(1);
  const std::string before = a.state();
  EXPECT_THROW(a.set_state("not a state"), Error);
  EXPECT_THROW(a.set_state(before + " 12 extra"), Error);
  EXPECT_EQ(a.state(), before);
}

}  // namespace
}  // namespace affmap::core
