#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/cmm/model.h"
#include "engine/core/error.h"
#include "synthetic.h"

namespace affmap::engine::cmm {
namespace {

using core::Label;
using testing::point;

struct Trained {
  Model model;
  testing::Stream rest;
};

// A 48-d model with structure (two blobs per class) and a 2-d one that split.
Trained trained_48d(std::size_t n) {
  const std::vector<testing::Blob> blobs = {{testing::random_mean(48, 1), 0.05f, Label::effect},
                                            {testing::random_mean(48, 2), 0.05f, Label::effect},
                                            {testing::random_mean(48, 3), 0.05f, Label::no_effect}};
  testing::Stream s = testing::draw(blobs, n + 100, 4);
  Model model(48);
  for (std::size_t i = 0; i < n; ++i) model.add(s.features[i], s.labels[i]);
  testing::Stream rest{{s.features.begin() + static_cast<std::ptrdiff_t>(n), s.features.end()},
                       {s.labels.begin() + static_cast<std::ptrdiff_t>(n), s.labels.end()}};
  return {std::move(model), std::move(rest)};
}

Trained trained_2d_with_splits(std::size_t n) {
  Options options;
  options.initial_variance = 0.1;
  options.seed = 17;
  testing::Stream s = testing::draw({{point({-3, 0}), 0.3f, Label::effect},
                                     {point({3, 0}), 0.3f, Label::effect},
                                     {point({0, 0}), 0.3f, Label::no_effect}},
                                    n + 100, 6);
  Model model(2, options);
  for (std::size_t i = 0; i < n; ++i) model.add(s.features[i], s.labels[i]);
  testing::Stream rest{{s.features.begin() + static_cast<std::ptrdiff_t>(n), s.features.end()},
                       {s.labels.begin() + static_cast<std::ptrdiff_t>(n), s.labels.end()}};
  return {std::move(model), std::move(rest)};
}

// 48-d overlapping mixtures under the prior estimator (splits and merges
// within the first hundred samples).
Trained trained_prior(std::size_t n, DensityUnit unit) {
  Options options;
  options.covariance = CovarianceEstimator::prior;
  options.density_unit = unit;
  options.seed = 5;
  testing::MixtureSpec spec;
  spec.between = 0.03;
  testing::Mixture mixture(spec, 8);
  testing::Stream s = mixture.draw(n + 100);
  Model model(48, options);
  for (std::size_t i = 0; i < n; ++i) model.add(s.features[i], s.labels[i]);
  testing::Stream rest{{s.features.begin() + static_cast<std::ptrdiff_t>(n), s.features.end()},
                       {s.labels.begin() + static_cast<std::ptrdiff_t>(n), s.labels.end()}};
  return {std::move(model), std::move(rest)};
}

void expect_round_trip_exact(const Trained& t) {
  const std::string text = t.model.to_json_string();
  const Model restored = Model::from_json_string(text);
  EXPECT_EQ(restored.to_json_string(), text);
  const Eigen::MatrixXf queries = testing::as_matrix(t.rest.features);
  const Scores a = t.model.evaluate(queries), b = restored.evaluate(queries);
  for (Eigen::Index i = 0; i < queries.cols(); ++i) {
    ASSERT_EQ(a.probability[i], b.probability[i]);  // bit-identical
    ASSERT_EQ(a.confidence[i], b.confidence[i]);
    ASSERT_EQ(a.choice_weight[i], b.choice_weight[i]);
  }
  for (std::size_t k = 0; k < t.model.components().size(); ++k) {
    EXPECT_EQ(t.model.components()[k].gaussian.mean(), restored.components()[k].gaussian.mean());
    EXPECT_EQ(t.model.components()[k].gaussian.covariance(),
              restored.components()[k].gaussian.covariance());
  }
}

TEST(ModelJson, RoundTripIsExact48d) { expect_round_trip_exact(trained_48d(150)); }

TEST(ModelJson, RoundTripIsExactWithSplits) {
  const Trained t = trained_2d_with_splits(200);
  ASSERT_GE(t.model.statistics().splits, 1u);
  expect_round_trip_exact(t);
}

TEST(ModelJson, RoundTripIsExactWithThePriorEstimator) {
  for (DensityUnit unit : {DensityUnit::feature, DensityUnit::data}) {
    const Trained t = trained_prior(150, unit);
    ASSERT_GE(t.model.statistics().splits, 1u);
    expect_round_trip_exact(t);
    const Model restored = Model::from_json_string(t.model.to_json_string());
    EXPECT_EQ(restored.log_density_unit(), t.model.log_density_unit());
    for (core::Label label : {Label::effect, Label::no_effect}) {
      EXPECT_EQ(restored.prior_scale(label).psi, t.model.prior_scale(label).psi);
    }
  }
}

TEST(ModelJson, PriorEstimatorContinuesIdenticallyFromAnyPoint) {
  // Early cuts restore classes whose Ψ is still borrowed from the others.
  for (std::size_t cut : {1u, 2u, 3u, 7u, 60u, 120u}) {
    Trained t = trained_prior(cut, DensityUnit::data);
    Model resumed = Model::from_json_string(t.model.to_json_string());
    for (std::size_t i = 0; i < t.rest.features.size(); ++i) {
      t.model.add(t.rest.features[i], t.rest.labels[i]);
      resumed.add(t.rest.features[i], t.rest.labels[i]);
    }
    EXPECT_EQ(resumed.to_json_string(), t.model.to_json_string()) << "cut " << cut;
    const Eigen::MatrixXf q = testing::as_matrix(t.rest.features);
    const Scores a = t.model.evaluate(q), b = resumed.evaluate(q);
    for (Eigen::Index i = 0; i < q.cols(); ++i) {
      ASSERT_EQ(a.probability[i], b.probability[i]) << "cut " << cut;
      ASSERT_EQ(a.confidence[i], b.confidence[i]) << "cut " << cut;
    }
  }
}

TEST(ModelJson, EmptyModelRoundTrips) {
  const Model empty(5);
  EXPECT_EQ(Model::from_json(empty.to_json()).to_json(), empty.to_json());
}

TEST(ModelJson, TrainingAfterRestoreEqualsTrainingWithoutInterruption) {
  for (Trained t : {trained_48d(80), trained_2d_with_splits(80)}) {
    Model resumed = Model::from_json_string(t.model.to_json_string());
    for (std::size_t i = 0; i < t.rest.features.size(); ++i) {
      t.model.add(t.rest.features[i], t.rest.labels[i]);
      resumed.add(t.rest.features[i], t.rest.labels[i]);
    }
    EXPECT_EQ(resumed.to_json_string(), t.model.to_json_string());
  }
}

std::string load_error(const nlohmann::json& state) {
  try {
    Model::from_json(state);
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ModelJson, CorruptStatesAreRejectedByName) {
  const nlohmann::json good = trained_2d_with_splits(60).model.to_json();
  ASSERT_EQ(load_error(good), "(accepted)");

  EXPECT_EQ(load_error(nlohmann::json::array()), "cmm model state: must be a JSON object");
  auto with = [&](auto&& change) {
    nlohmann::json s = good;
    change(s);
    return load_error(s);
  };
  EXPECT_EQ(with([](auto& s) { s["version"] = 99; }),
            "cmm model state: version 99 is newer than this program reads (1): upgrade affmap");
  EXPECT_EQ(with([](auto& s) { s.erase("rng"); }), "cmm model state: missing field \"rng\"");
  EXPECT_EQ(with([](auto& s) { s["format"] = "other"; }),
            "cmm model state: format must be \"affmap.cmm.model\"");
  EXPECT_EQ(with([](auto& s) { s["components"][0]["members"][0] = 1000; }),
            "cmm model state: components[0].members[0] = 1000 is out of range (60 samples)");
  EXPECT_EQ(with([](auto& s) { s["features"][3] = {1.0}; }),
            "cmm model state: features[3] must be an array of 2 numbers");
  EXPECT_EQ(with([](auto& s) { s["features"][3][1] = "x"; }),
            "cmm model state: features[3][1] is not a number");
  EXPECT_EQ(with([](auto& s) { s["labels"][0] = 2; }),
            "cmm model state: labels[0] must be 0 or 1, got 2");
  EXPECT_EQ(with([](auto& s) { s["rng"] = "garbage"; }),
            "cmm model state: rng: random generator state is not a valid mt19937_64 state");
  EXPECT_EQ(with([](auto& s) { s["options"]["alpha"] = 3; }),
            "cmm model state: options: cmm option alpha must be in (0, 1), got 3");
  EXPECT_EQ(with([](auto& s) {
              auto& m = s["components"][0]["members"];
              m.push_back(m[0]);
            }),
            "cmm model state: components[0].members[" +
                std::to_string(good["components"][0]["members"].size()) + "]: sample " +
                std::to_string(good["components"][0]["members"][0].get<int>()) +
                " is already in components[0]");
  EXPECT_EQ(with([](auto& s) { s["components"].erase(s["components"].size() - 1); }).rfind(
                "cmm model state: sample ", 0),
            0u);
  EXPECT_EQ(load_error(nlohmann::json::parse("{}")), "cmm model state: missing field \"format\"");
  try {
    Model::from_json_string("{\"format\": ");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cmm model state: not valid JSON", 0), 0u);
  }
}

}  // namespace
}  // namespace affmap::engine::cmm
