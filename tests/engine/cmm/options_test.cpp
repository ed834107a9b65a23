#include "engine/cmm/options.h"

#include <cmath>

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
  EXPECT_EQ(o.covariance, CovarianceEstimator::paper);
  EXPECT_EQ(o.density_unit, DensityUnit::feature);
  EXPECT_DOUBLE_EQ(o.prior_strength, 1.0);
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
  o = Options{};
  o.prior_strength = 0.01;
  EXPECT_EQ(message_of([&] { o.validate(); }),
            "cmm option prior_strength must be in [0.05, 100], got 0.01");
  o.prior_strength = std::nan("");
  EXPECT_EQ(message_of([&] { o.validate(); }),
            "cmm option prior_strength must be in [0.05, 100], got nan");
  o = Options{};
  o.covariance = static_cast<CovarianceEstimator>(7);
  EXPECT_EQ(message_of([&] { o.validate(); }), "cmm option covariance has an invalid value 7");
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
            "unknown cmm option \"alpah\" (expected alpha, k_max, covariance, initial_variance, "
            "prior_strength, density_unit, seed)");
  EXPECT_EQ(message_of([] { options_from_json({{"k_max", "4"}}); }),
            "cmm option k_max must be an integer");
  EXPECT_EQ(message_of([] { options_from_json({{"seed", -1}}); }),
            "cmm option seed must be a non-negative integer");
  EXPECT_EQ(message_of([] { options_from_json({{"alpha", 0.0}}); }),
            "cmm option alpha must be in (0, 1), got 0");
}

TEST(Options, CovarianceEstimatorAndDensityUnitFromJson) {
  Options o;
  o.covariance = CovarianceEstimator::prior;
  o.prior_strength = 2.5;
  o.density_unit = DensityUnit::data;
  const nlohmann::json json = to_json(o);
  EXPECT_EQ(json["covariance"], "prior");
  EXPECT_EQ(json["density_unit"], "data");
  const Options back = options_from_json(json);
  EXPECT_EQ(back.covariance, CovarianceEstimator::prior);
  EXPECT_EQ(back.density_unit, DensityUnit::data);
  EXPECT_EQ(back.prior_strength, 2.5);
  // Absent keys keep the paper's choices (states written before the keys existed).
  const Options old = options_from_json({{"alpha", 0.6}, {"k_max", 4}, {"initial_variance", 0.01}});
  EXPECT_EQ(old.covariance, CovarianceEstimator::paper);
  EXPECT_EQ(old.density_unit, DensityUnit::feature);

  EXPECT_EQ(message_of([] { options_from_json({{"covariance", "ledoit"}}); }),
            "cmm option covariance must be \"paper\" or \"prior\", got \"ledoit\"");
  EXPECT_EQ(message_of([] { options_from_json({{"covariance", 1}}); }),
            "cmm option covariance must be a string");
  EXPECT_EQ(message_of([] { options_from_json({{"density_unit", "pixel"}}); }),
            "cmm option density_unit must be \"feature\" or \"data\", got \"pixel\"");
  EXPECT_EQ(message_of([] { options_from_json({{"prior_strength", "1"}}); }),
            "cmm option prior_strength must be a number");
  EXPECT_EQ(message_of([] { options_from_json({{"prior_strength", 200}}); }),
            "cmm option prior_strength must be in [0.05, 100], got 200");
  EXPECT_EQ(covariance_estimator_from_string("prior"), CovarianceEstimator::prior);
  EXPECT_EQ(density_unit_from_string("feature"), DensityUnit::feature);
}

}  // namespace
}  // namespace affmap::engine::cmm
