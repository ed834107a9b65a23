#include "engine/cmm/model.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/cmm/intersection.h"
#include "engine/cmm/uncertainty.h"
#include "engine/core/error.h"
#include "synthetic.h"

namespace affmap::engine::cmm {
namespace {

using core::Label;
using testing::point;

// Every sample in exactly one component of its own label; K_max respected.
void expect_consistent(const Model& model) {
  std::vector<int> owners(model.sample_count(), 0);
  std::size_t per_class[2] = {0, 0};
  for (const Component& c : model.components()) {
    ++per_class[core::to_int(c.label)];
    for (std::size_t i : c.members) {
      ASSERT_LT(i, model.sample_count());
      EXPECT_EQ(model.labels()[i], c.label);
      ++owners[i];
    }
  }
  for (int o : owners) EXPECT_EQ(o, 1);
  EXPECT_LE(per_class[0], static_cast<std::size_t>(model.options().k_max));
  EXPECT_LE(per_class[1], static_cast<std::size_t>(model.options().k_max));
}

std::size_t component_samples(const Model& model, Label label) {
  std::size_t n = 0;
  for (const Component& c : model.components()) n += c.label == label ? c.size() : 0;
  return n;
}

double balanced_accuracy(const Model& model, const testing::Stream& test) {
  const Eigen::VectorXd p = model.evaluate(testing::as_matrix(test.features)).probability;
  double tp = 0, fn = 0, tn = 0, fp = 0;
  for (std::size_t i = 0; i < test.labels.size(); ++i) {
    const bool yes = p[static_cast<Eigen::Index>(i)] > 0.5;
    if (test.labels[i] == Label::effect) (yes ? tp : fn) += 1; else (yes ? fp : tn) += 1;
  }
  return 0.5 * (tp / (tp + fn) + tn / (tn + fp));
}

TEST(Model, EmptyModelSaysOneHalf) {
  const Model model(48);
  const core::Feature x = testing::random_mean(48, 3);
  EXPECT_EQ(model.probability(x), 0.5);
  EXPECT_EQ(model.confidence(x), 0.0);
  EXPECT_EQ(model.uncertainty(x), 1.0);
  EXPECT_EQ(model.choice_weight(x), 1.0);
}

TEST(Model, OneSamplePerClassFallsOnTheRightSide) {
  Model model(48);
  const core::Feature a = testing::random_mean(48, 10), b = testing::random_mean(48, 11);
  model.add(a, Label::effect);
  model.add(b, Label::no_effect);
  core::Feature near_a = a, near_b = b;
  near_a.array() += 0.01f;
  near_b.array() -= 0.01f;
  EXPECT_GT(model.probability(a), 0.99);
  EXPECT_GT(model.probability(near_a), 0.5);
  EXPECT_LT(model.probability(b), 0.01);
  EXPECT_LT(model.probability(near_b), 0.5);
  // Far from everything, the model knows nothing: back to one half.
  const core::Feature far = core::Feature::Constant(48, 50.0f);
  EXPECT_NEAR(model.probability(far), 0.5, 1e-12);
}

TEST(Model, SeparableBlobsIn48dReachBalancedAccuracy95) {
  const std::size_t p = 48;
  const std::vector<testing::Blob> blobs = {
      {testing::random_mean(p, 21), 0.05f, Label::effect},
      {testing::random_mean(p, 22), 0.05f, Label::effect},
      {testing::random_mean(p, 23), 0.05f, Label::no_effect},
      {testing::random_mean(p, 24), 0.05f, Label::no_effect}};
  const testing::Stream train = testing::draw(blobs, 200, 100);
  const testing::Stream test = testing::draw(blobs, 400, 200);
  Model model(p);
  for (std::size_t i = 0; i < train.features.size(); ++i) {
    model.add(train.features[i], train.labels[i]);
    expect_consistent(model);
  }
  EXPECT_GE(balanced_accuracy(model, test), 0.95);
  EXPECT_EQ(component_samples(model, Label::effect), model.sample_count(Label::effect));
  EXPECT_EQ(component_samples(model, Label::no_effect), model.sample_count(Label::no_effect));
}

// 2-d: effects in two blobs left and right, non-effects between them. The
// first effect component spans both blobs, its ellipsoid holds the
// non-effect mean, so it must split in two. (Small spreads: the densities
// must be well above 1 for P(e|x) to leave one half, see the formula.)
testing::Stream overlapping_stream(std::size_t n, unsigned seed) {
  return testing::draw({{point({-3, 0}), 0.05f, Label::effect},
                        {point({3, 0}), 0.05f, Label::effect},
                        {point({0, 0}), 0.05f, Label::no_effect}},
                       n, seed);
}

TEST(Model, OverlappingClassesTriggerSplits) {
  Model model(2);
  const testing::Stream s = overlapping_stream(300, 5);
  for (std::size_t i = 0; i < s.features.size(); ++i) {
    model.add(s.features[i], s.labels[i]);
    expect_consistent(model);
  }
  EXPECT_GE(model.statistics().splits, 1u);
  EXPECT_GE(model.component_count(Label::effect), 2u);
  EXPECT_GT(model.probability(point({-3, 0})), 0.9);
  EXPECT_GT(model.probability(point({3, 0})), 0.9);
  EXPECT_LT(model.probability(point({0, 0})), 0.1);
}

TEST(Model, KmaxIsNeverExceededAndSizesAddUp) {
  for (int k_max : {1, 2, 3}) {
    Options options;
    options.k_max = k_max;
    options.initial_variance = 0.1;
    options.seed = 9;
    Model model(2, options);
    // Many interleaved blobs: constant pressure to split.
    std::vector<testing::Blob> blobs;
    for (int i = 0; i < 8; ++i) {
      blobs.push_back({point({float(i), float(i % 3)}), 0.25f, i % 2 ? Label::effect : Label::no_effect});
    }
    const testing::Stream s = testing::draw(blobs, 400, 77);
    for (std::size_t i = 0; i < s.features.size(); ++i) {
      model.add(s.features[i], s.labels[i]);
      ASSERT_LE(model.component_count(Label::effect), static_cast<std::size_t>(k_max));
      ASSERT_LE(model.component_count(Label::no_effect), static_cast<std::size_t>(k_max));
      ASSERT_EQ(component_samples(model, Label::effect), model.sample_count(Label::effect));
      ASSERT_EQ(component_samples(model, Label::no_effect), model.sample_count(Label::no_effect));
    }
    if (k_max > 1) {
      EXPECT_GE(model.statistics().splits, 1u) << "k_max " << k_max;
    }
  }
}

TEST(Model, SameClassOverlappingComponentsMerge) {
  // A state with two effect components drawn from the same blob, then one
  // more effect sample: the component it joins has the other's mean in its
  // ellipsoid, so they merge.
  const testing::Stream blob = testing::draw({{point({1, 1}), 0.5f, Label::effect}}, 40, 3);
  Model seed_model(2);
  nlohmann::json state = seed_model.to_json();
  std::vector<std::size_t> first, second;
  for (std::size_t i = 0; i < blob.features.size(); ++i) {
    state["features"].push_back({blob.features[i][0], blob.features[i][1]});
    state["labels"].push_back(1);
    (i % 2 ? second : first).push_back(i);
  }
  state["features"].push_back({10.0, 10.0});
  state["labels"].push_back(0);
  state["components"] = {{{"label", 1}, {"members", first}},
                         {{"label", 1}, {"members", second}},
                         {{"label", 0}, {"members", {40}}}};
  Model model = Model::from_json(state);
  ASSERT_EQ(model.component_count(Label::effect), 2u);
  model.add(point({1.1f, 0.9f}), Label::effect);
  EXPECT_EQ(model.component_count(Label::effect), 1u);
  EXPECT_EQ(model.statistics().merges, 1u);
  expect_consistent(model);
  EXPECT_EQ(component_samples(model, Label::effect), 41u);
}

TEST(Model, HandComputedProbabilityConfidenceAndChoice) {
  // 1-d, three effect samples {0, 1, 2}: μ = 1, Σ = (2 + c) / 3.
  Options options;
  options.initial_variance = 0.01;
  Model model(1, options);
  for (float v : {0.0f, 1.0f, 2.0f}) model.add(point({v}), Label::effect);
  const double sigma2 = (2.0 + 0.01) / 3.0;
  const double x = 2.5;
  const double d2 = (x - 1.0) * (x - 1.0) / sigma2;
  const double density = std::exp(-0.5 * d2) / std::sqrt(2 * M_PI * sigma2);
  const double p = (1 + density) / (2 + density);
  EXPECT_NEAR(model.probability(point({2.5f})), p, 1e-12);
  // Confidence: F(1,2) survival, closed form 1 − t/√(2 + t²).
  const double scale = (3.0 - 1) * 1 / (3.0 - 1) * (3.0 + 1) / 3.0;
  const double t = std::sqrt(d2 / scale);
  const double c = 1.0 - t / std::sqrt(2.0 + t * t);
  EXPECT_NEAR(model.confidence(point({2.5f})), c, 1e-12);
  // Effects are the majority here (3 vs 0): u = f(1 − p).
  const double u = uncertainty_function(1.0 - p);
  EXPECT_NEAR(model.uncertainty(point({2.5f})), u, 1e-12);
  EXPECT_NEAR(model.choice_weight(point({2.5f})), u * (1.0 - c), 1e-12);
  // At the mean the model is fully confident: nothing to learn there.
  EXPECT_NEAR(model.confidence(point({1.0f})), 1.0, 1e-12);
  EXPECT_NEAR(model.choice_weight(point({1.0f})), 0.0, 1e-12);
}

TEST(Model, ChoiceWeightIsHighestWhereTheModelIsUncertain) {
  Model model(48);
  const core::Feature a = testing::random_mean(48, 30), b = testing::random_mean(48, 31);
  model.add(a, Label::effect);
  model.add(b, Label::no_effect);
  // The point between them where P(e|x) crosses one half.
  core::Feature lo = a, hi = b, mid = a;
  for (int i = 0; i < 60; ++i) {
    mid = (lo + hi) / 2;
    (model.probability(mid) > 0.5 ? lo : hi) = mid;
  }
  EXPECT_NEAR(model.probability(mid), 0.5, 0.05);
  EXPECT_GT(model.choice_weight(mid), model.choice_weight(a));
  EXPECT_GT(model.choice_weight(mid), model.choice_weight(b));
  EXPECT_GT(model.choice_weight(mid), 0.99);
}

TEST(Model, HugeDensitiesDoNotOverflow) {
  // 48-d with c = 1e-14: the density at a sample is ~e^+728, beyond a
  // double's range (e^709); between the samples it is ~e^−(10^4). Log space
  // keeps both exact enough to classify.
  Options options;
  options.initial_variance = 1e-14;
  Model model(48, options);
  const core::Feature a = testing::random_mean(48, 40) * 1e-5f;
  const core::Feature b = testing::random_mean(48, 41) * 1e-5f;
  model.add(a, Label::effect);
  model.add(b, Label::no_effect);
  EXPECT_GT(model.probability(a), 1.0 - 1e-12);
  EXPECT_LT(model.probability(b), 1e-12);
  const core::Feature mid = (a + b) / 2;
  EXPECT_TRUE(std::isfinite(model.probability(mid)));
  EXPECT_TRUE(std::isfinite(model.choice_weight(mid)));
  EXPECT_NEAR(model.probability(mid), 0.5, 1e-6);  // equidistant: both terms equal
}

TEST(Model, TinyDensitiesDoNotUnderflowToNaN) {
  // c = 1e6: every density is below e^−300; the "1 +" of the formula then
  // dominates and the model rightly says one half, finite everywhere.
  Options options;
  options.initial_variance = 1e6;
  Model model(48, options);
  const core::Feature a = testing::random_mean(48, 40) * 1e3f;
  const core::Feature b = testing::random_mean(48, 41) * 1e3f;
  model.add(a, Label::effect);
  model.add(b, Label::no_effect);
  for (const core::Feature& q : {a, b, core::Feature(a * 100.0f)}) {
    EXPECT_EQ(model.probability(q), 0.5);
    EXPECT_TRUE(std::isfinite(model.choice_weight(q)));
  }
}

TEST(Model, EvaluateEqualsSinglePointCallsBitForBit) {
  Model model(48);
  const testing::Stream s = testing::draw({{testing::random_mean(48, 50), 0.05f, Label::effect},
                                           {testing::random_mean(48, 51), 0.05f, Label::no_effect}},
                                          150, 52);
  for (std::size_t i = 0; i < 120; ++i) model.add(s.features[i], s.labels[i]);
  std::vector<core::Feature> queries(s.features.begin() + 120, s.features.end());
  const Scores scores = model.evaluate(testing::as_matrix(queries));
  for (std::size_t j = 0; j < queries.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    EXPECT_EQ(scores.probability[i], model.probability(queries[j]));
    EXPECT_EQ(scores.confidence[i], model.confidence(queries[j]));
    EXPECT_EQ(scores.choice_weight[i], model.choice_weight(queries[j]));
  }
}

TEST(Model, SameSeedSameModel) {
  const testing::Stream s = overlapping_stream(200, 8);
  Options options;
  options.initial_variance = 0.1;
  Model a(2, options), b(2, options);
  for (std::size_t i = 0; i < s.features.size(); ++i) {
    a.add(s.features[i], s.labels[i]);
    b.add(s.features[i], s.labels[i]);
  }
  EXPECT_EQ(a.to_json(), b.to_json());
}

TEST(Model, RebuildEqualsTrainingInOrder) {
  const testing::Stream s = overlapping_stream(150, 12);
  Options options;
  options.initial_variance = 0.1;
  options.seed = 3;
  Model trained(2, options);
  std::vector<core::Sample> samples;
  for (std::size_t i = 0; i < s.features.size(); ++i) {
    trained.add(s.features[i], s.labels[i]);
    samples.push_back({s.features[i], s.labels[i], core::LabelSource::detector, std::int64_t(i)});
  }
  EXPECT_EQ(Model::rebuild(2, options, samples).to_json(), trained.to_json());
  // A corrected label gives another model, with the sample in the other class.
  samples[10].label = core::opposite(samples[10].label);
  const Model corrected = Model::rebuild(2, options, samples);
  EXPECT_EQ(corrected.labels()[10], samples[10].label);
  EXPECT_NE(corrected.to_json(), trained.to_json());
}

TEST(Model, BadInputIsRejectedAndLeavesTheModelUnchanged) {
  Model model(4);
  model.add(point({0, 0, 0, 0}), Label::effect);
  const nlohmann::json before = model.to_json();
  auto message = [&](const core::Feature& f) -> std::string {
    try {
      model.add(f, Label::no_effect);
    } catch (const Error& e) {
      return e.what();
    }
    return "(accepted)";
  };
  EXPECT_EQ(message(point({0, 0, 0})), "sample 1: feature has 3 values, expected 4");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(message(point({0, nan, 0, 0})), "sample 1: feature value 1 is NaN");
  EXPECT_EQ(message(point({0, 0, 0, inf})), "sample 1: feature value 3 is infinite");
  EXPECT_EQ(model.to_json(), before);
  EXPECT_THROW(model.probability(point({1, 2})), Error);
  EXPECT_THROW(model.evaluate(Eigen::MatrixXf::Zero(3, 5)), Error);
  EXPECT_THROW(Model(0), Error);
  Options bad;
  bad.alpha = 2;
  EXPECT_THROW(Model(4, bad), Error);
}

TEST(Model, RebuildNamesTheBadSample) {
  const testing::Stream s = overlapping_stream(10, 1);
  std::vector<core::Sample> samples;
  for (std::size_t i = 0; i < s.features.size(); ++i) samples.push_back({s.features[i], s.labels[i]});
  samples[4].feature = point({1, 2, 3});
  try {
    Model::rebuild(2, Options{}, samples);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "sample 4: feature has 3 values, expected 2");
  }
}

}  // namespace
}  // namespace affmap::engine::cmm
