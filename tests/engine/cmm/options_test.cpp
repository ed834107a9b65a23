#include "engine/cmm/options.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "tests/support/error_message.h"

namespace affmap::engine::cmm {
namespace {

using affmap::testing::message_of;


TEST(Options, DefaultsAreThePapersAndValidate) {
  const Options o;
  EXPECT_DOUBLE_EQ(o.alpha, 0.6);
  EXPECT_EQ(o.k_max, 4);
  EXPECT_NO_THROW(o.validate());
}

TEST(Options, OutOfRangeValuesAreNamed) {
  Options o;
  o.alpha = 1.5;
  EXPECT_EQ(message_of([&] { o.validate(); }), "cmm option alpha must be in (0, 1), got 1.5");
  o = Options{};
  o.k_max = 0;
  EXPECT_EQ(message_of([&] { o.validate(); }), "cmm option k_max must be in [1, 64], got 0");
  o = Options{};
  o.initial_variance = -1;
  EXPECT_EQ(message_of([&] { o.validate(); }),
            "cmm option initial_variance must be in (0, 1e6], got -1");
}

TEST(Options, JsonRoundTripAndRejection) {
  Options o;
  o.alpha = 0.3;
  o.k_max = 7;
  o.seed = 1234567890123ULL;
  const Options back = options_from_json(to_json(o));
  EXPECT_EQ(back.alpha, o.alpha);
  EXPECT_EQ(back.k_max, o.k_max);
  EXPECT_EQ(back.seed, o.seed);
  EXPECT_EQ(message_of([] { options_from_json({{"alpah", 0.5}}); }),
            "unknown cmm option \"alpah\" (expected alpha, k_max, initial_variance, seed)");
  EXPECT_EQ(message_of([] { options_from_json({{"k_max", "4"}}); }),
            "cmm option k_max must be an integer");
  EXPECT_EQ(message_of([] { options_from_json({{"seed", -1}}); }),
            "cmm option seed must be a non-negative integer");
  EXPECT_EQ(message_of([] { options_from_json({{"alpha", 0.0}}); }),
            "cmm option alpha must be in (0, 1), got 0");
}

}  // namespace
}  // namespace affmap::engine::cmm
