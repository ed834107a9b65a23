#include "engine/explore/choice.h"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/explore/scoring.h"
#include "tests/support/error_message.h"

namespace affmap::engine::explore {
namespace {

TEST(Coverage, APlaceActedOnIsChosenLessAndEveryPlaceKeepsAShare) {
  Eigen::VectorXd w(3);
  w << 0.0, 0.5, 1.0;  // the model is sure of the first: the paper's choice never picks it
  const std::vector<Eigen::Vector3f> centres = {{0, 0, 1}, {0.2f, 0, 1}, {0.4f, 0, 1}};
  Coverage c;
  EXPECT_EQ(covered(w, centres, {}, c), w);  // off by default: the paper's choice
  c.radius = 0.05;
  c.visits = 2.0;
  c.floor = 0.2;
  // The third was acted on twice (within 5 cm), the second once 6 cm away (not counted).
  const std::vector<Eigen::Vector3f> visited = {{0.41f, 0, 1}, {0.39f, 0.01f, 1}, {0.2f, 0.06f, 1}};
  const Eigen::VectorXd v = covered(w, centres, visited, c);
  const double floor = 0.2 * 0.5;
  EXPECT_DOUBLE_EQ(v[0], floor);
  EXPECT_DOUBLE_EQ(v[1], 0.5 + floor);
  EXPECT_DOUBLE_EQ(v[2], (1.0 + floor) * std::exp(-1.0));
}

TEST(Coverage, OptionsAreReadAndCheckedByName) {
  const ExplorationOptions o = exploration_from_json(
      nlohmann::json::parse(R"({"coverage": {"radius": 0.06, "visits": 3, "floor": 0.1}})"));
  EXPECT_DOUBLE_EQ(o.coverage.radius, 0.06);
  EXPECT_DOUBLE_EQ(o.coverage.visits, 3.0);
  EXPECT_DOUBLE_EQ(o.coverage.floor, 0.1);
  EXPECT_EQ(to_json(o)["coverage"]["radius"], 0.06);
  EXPECT_FALSE(ExplorationOptions{}.coverage.on());
  EXPECT_EQ(affmap::testing::message_of(
                [] { exploration_from_json(nlohmann::json::parse(R"({"coverage": {"radius": 0.001}})")); }),
            "exploration option coverage.radius must be 0 or in [0.005, 1] m, got 0.001");
  EXPECT_EQ(affmap::testing::message_of(
                [] { exploration_from_json(nlohmann::json::parse(R"({"coverage": {"reach": 1}})")); }),
            "unknown exploration option \"coverage.reach\" (expected radius, visits, floor)");
  EXPECT_EQ(affmap::testing::message_of(
                [] { exploration_from_json(nlohmann::json::parse(R"({"coverage": {"visits": 0}})")); }),
            "exploration option coverage.visits must be in (0, 1000], got 0");
}

/// Six 3-d features: four close together, one a little apart, one far.
Eigen::MatrixXf clustered(float scale) {
  Eigen::MatrixXf f(3, 6);
  f << 0.0f, 0.1f, 0.0f, 0.1f, 0.5f, 4.0f,  //
      0.0f, 0.0f, 0.1f, 0.1f, 0.5f, 4.0f,   //
      0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f;
  return f * scale;
}

TEST(Density, TheClusterIsDenserThanWhatStandsApartAtAnyScale) {
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(6);
  const Eigen::VectorXd d = feature_density(clustered(1.0f), ones);
  EXPECT_DOUBLE_EQ(d.maxCoeff(), 1.0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_GT(d[i], d[4]) << i;
    EXPECT_GT(d[4], d[5]);
  }
  // h² is the data's own: features ×100 give the same densities.
  const Eigen::VectorXd scaled = feature_density(clustered(100.0f), ones);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(scaled[i], d[i], 1e-9) << i;
  // Counted by the requirements' probability: with the cluster worth
  // nothing, the far pair's own neighbourhood is what is dense.
  Eigen::VectorXd far_only = Eigen::VectorXd::Zero(6);
  far_only[4] = far_only[5] = 1.0;
  const Eigen::VectorXd w = feature_density(clustered(1.0f), far_only);
  EXPECT_GT(w[4], w[0]);
  // Nothing to count: no density.
  EXPECT_EQ(feature_density(clustered(1.0f), Eigen::VectorXd::Zero(6)), ones);
  EXPECT_EQ(feature_density(Eigen::MatrixXf::Zero(3, 1), Eigen::VectorXd::Ones(1)), Eigen::VectorXd::Ones(1));
}

TEST(ChoiceWeights, DensityAndNoveltyAreReadCheckedAndOffByDefault) {
  struct Option {
    const char* key;
    double ExplorationOptions::*option;
    double ChoiceRule::*rule;
  };
  for (const Option& o : {Option{"density", &ExplorationOptions::density, &ChoiceRule::density},
                          Option{"novelty", &ExplorationOptions::novelty, &ChoiceRule::novelty}}) {
    const std::string key = o.key;
    EXPECT_DOUBLE_EQ(exploration_from_json({{key, 1}}).*o.option, 1.0) << key;
    EXPECT_EQ(to_json(ExplorationOptions{})[key], 0.0) << key;
    EXPECT_EQ(testing::message_of([&] { exploration_from_json({{key, 5}}); }),
              "exploration option " + key + " must be in [0, 4], got 5");
    EXPECT_EQ(testing::message_of([&] { exploration_from_json({{key, -1}}); }),
              "exploration option " + key + " must be in [0, 4], got -1");
    ExplorationOptions e;
    e.*o.option = 2.0;
    EXPECT_EQ(choice_rule(AffordanceSpec{}, e, false).*o.rule, 2.0) << key;
    EXPECT_EQ(choice_rule(AffordanceSpec{}, e, true).*o.rule, 2.0) << key;
  }
}

TEST(Novelty, WhatIsLikeALearntFeatureIsDrawnLessAtAnyScale) {
  // Learnt: the first of the cluster. Its twin is novelty 0, its neighbours
  // a little more, what stands apart a full share.
  std::vector<core::Feature> learnt = {clustered(1.0f).col(0)};
  const Eigen::VectorXd v = feature_novelty(clustered(1.0f), learnt);
  EXPECT_DOUBLE_EQ(v[0], 0.0);
  for (int i = 1; i < 4; ++i) {
    EXPECT_GT(v[i], 0.0) << i;
    EXPECT_LT(v[i], v[4]) << i;
  }
  EXPECT_DOUBLE_EQ(v[5], 1.0);  // capped: far beyond the median distance
  EXPECT_LE(v.maxCoeff(), 1.0);
  // h² is the scene's own: features and what was learnt ×100 give the same.
  const Eigen::VectorXd scaled = feature_novelty(clustered(100.0f), {clustered(100.0f).col(0)});
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(scaled[i], v[i], 1e-6) << i;  // float features
  // The closest learnt feature counts: learning the far one too zeroes it.
  learnt.push_back(clustered(1.0f).col(5));
  EXPECT_DOUBLE_EQ(feature_novelty(clustered(1.0f), learnt)[5], 0.0);
  // Nothing learnt yet: no novelty.
  EXPECT_EQ(feature_novelty(clustered(1.0f), {}), Eigen::VectorXd::Ones(6));
}

TEST(Novelty, WeighsTheCmmsChoiceAndItsBootstrapButNotRandoms) {
  cmm::Model model(3, cmm::Options{});
  model.add(clustered(1.0f).col(0), core::Label::effect);
  Scene scene;
  scene.features = clustered(1.0f);
  scene.segmentation.segments.resize(6);
  ChoiceRule rule;
  rule.novelty = 1.0;
  rule.bootstrap = true;
  rule.bootstrap_choice = BootstrapChoice::uniform;
  const Eigen::VectorXd novelty = feature_novelty(scene.features, model.features());
  EXPECT_EQ(score_scene(scene, model, {}, rule, {}).choice_weights, novelty);
  rule.bootstrap = false;
  const Eigen::VectorXd cmm = score_scene(scene, model, {}, rule, {}).choice_weights;
  EXPECT_DOUBLE_EQ(cmm[0], 0.0);  // the learnt feature's twin
  rule.novelty = 0.0;
  const Eigen::VectorXd paper = score_scene(scene, model, {}, rule, {}).choice_weights;
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(cmm[i], paper[i] * novelty[i]) << i;
  rule.novelty = 1.0;
  rule.strategy = Strategy::random;
  EXPECT_EQ(score_scene(scene, model, {}, rule, {}).choice_weights, Eigen::VectorXd::Ones(6));
}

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
