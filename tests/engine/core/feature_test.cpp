#include "engine/core/feature.h"

#include <limits>

#include <gtest/gtest.h>

#include "engine/core/error.h"

namespace affmap::core {
namespace {

std::string message_of(const Feature& f, std::size_t dimension) {
  try {
    validate_feature(f, dimension, "sample 3");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ValidateFeature, AcceptsFiniteValuesOfTheRightSize) {
  EXPECT_EQ(message_of(Feature::Zero(48), 48), "");
}

TEST(ValidateFeature, NamesTheProblem) {
  EXPECT_EQ(message_of(Feature::Zero(47), 48), "sample 3: feature has 47 values, expected 48");
  Feature f = Feature::Zero(4);
  f[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(message_of(f, 4), "sample 3: feature value 2 is NaN");
  f[2] = -std::numeric_limits<float>::infinity();
  EXPECT_EQ(message_of(f, 4), "sample 3: feature value 2 is infinite");
}

}  // namespace
}  // namespace affmap::core
