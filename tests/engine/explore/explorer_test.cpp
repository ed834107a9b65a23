// The Explorer against a scripted world: 12 supervoxels whose 2-d features
// move slightly from scene to scene; supervoxels 6..11 afford the effect.
// Spreads are small so that densities are well above 1 (see cmm::Model).

#include "engine/explore/explorer.h"

#include <limits>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "tests/support/scripted_world.h"

namespace affmap::engine::explore {
namespace {

using core::Label;
constexpr std::size_t kSegments = testing::kScriptedSegments;
using testing::describe_scripted;
using testing::ScriptedDetector;

bool truth_of(std::size_t i) { return testing::scripted_truth(i); }
core::Observation observation(double stamp) { return testing::scripted_observation(stamp); }

AffordanceSpec spec(int bootstrap = 0) {
  AffordanceSpec s;
  s.name = "push";
  s.bootstrap.min_per_class = bootstrap;
  return s;
}

cmm::Options classifier() {
  cmm::Options o;
  o.initial_variance = 1e-4;
  return o;
}

Explorer make(AffordanceSpec s = spec(), std::uint64_t seed = 1,
              ExplorationOptions e = ExplorationOptions{},
              std::unique_ptr<EffectDetector> d = std::make_unique<ScriptedDetector>(),
              std::vector<Requirement> req = {}) {
  return Explorer(std::move(s), e, classifier(), 2, describe_scripted, std::move(d), std::move(req), seed);
}

std::vector<Interaction> run(Explorer& explorer, int iterations, double first_stamp = 0) {
  std::vector<Interaction> out;
  double stamp = first_stamp;
  while (static_cast<int>(out.size()) < iterations) {
    explorer.observe(observation(stamp++));  // each iteration starts from a new scene
    const auto action = explorer.next_action();
    EXPECT_TRUE(action);
    EXPECT_EQ(explorer.phase(), Phase::acting);
    core::Outcome outcome;
    auto interaction = explorer.outcome(outcome, observation(stamp++));
    EXPECT_TRUE(interaction);
    EXPECT_EQ(explorer.phase(), Phase::needs_observation);
    out.push_back(*interaction);
  }
  return out;
}

TEST(Explorer, LearnsTheScriptedAffordance) {
  Explorer explorer = make();
  const auto interactions = run(explorer, 60);
  EXPECT_EQ(explorer.iteration(), 60);
  EXPECT_EQ(explorer.model().sample_count(), 60u);
  for (std::size_t i = 0; i < interactions.size(); ++i) {
    EXPECT_EQ(interactions[i].iteration, static_cast<std::int64_t>(i + 1));
    ASSERT_TRUE(interactions[i].sample);
    EXPECT_EQ(interactions[i].sample->label,
              truth_of(interactions[i].action.segment_id) ? Label::effect : Label::no_effect);
    EXPECT_EQ(interactions[i].sample->source, core::LabelSource::detector);
    EXPECT_GT(interactions[i].choice_probability, 0.0);
  }
  std::vector<std::uint8_t> truth(kSegments);
  for (std::size_t i = 0; i < kSegments; ++i) truth[i] = truth_of(i);
  const Quality q = explorer.quality(truth);
  ASSERT_TRUE(q.balanced_accuracy);
  EXPECT_GT(*q.balanced_accuracy, 0.8);
  EXPECT_NEAR(explorer.choice_distribution().sum(), 1.0, 1e-12);
}

TEST(Explorer, PhasesAreEnforcedWithClearMessages) {
  Explorer explorer = make();
  try {
    explorer.next_action();
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "next_action() needs the explorer to be ready, it is needs_observation");
  }
  explorer.observe(observation(0));
  EXPECT_THROW(explorer.outcome(core::Outcome{}, observation(1)), Error);
  explorer.next_action();
  core::Outcome unreachable;
  unreachable.status = core::OutcomeStatus::unreachable;
  EXPECT_THROW(explorer.outcome(unreachable, observation(1)), Error);
  EXPECT_THROW(explorer.label(Label::effect), Error);
}

TEST(Explorer, BootstrapChoosesUniformlyUntilEachClassHasEnough) {
  Explorer explorer = make(spec(4));
  const auto interactions = run(explorer, 40);
  std::size_t effects = 0, others = 0;
  for (const Interaction& i : interactions) {
    const bool was_bootstrap = effects < 4 || others < 4;
    EXPECT_EQ(i.bootstrap, was_bootstrap) << "iteration " << i.iteration;
    EXPECT_EQ(i.sample->source,
              was_bootstrap ? core::LabelSource::bootstrap : core::LabelSource::detector);
    if (was_bootstrap) {
      EXPECT_NEAR(i.choice_probability, 1.0 / kSegments, 1e-12);
    }
    (i.sample->label == Label::effect ? effects : others) += 1;
  }
  EXPECT_FALSE(explorer.bootstrapping());
}

TEST(Explorer, UnreachableTargetsAreExcludedFromTheScene) {
  ExplorationOptions options;
  options.max_unreachable_per_scene = 100;
  Explorer explorer = make(spec(), 3, options);
  explorer.observe(observation(0));
  std::set<std::uint32_t> refused;
  core::Outcome unreachable;
  unreachable.status = core::OutcomeStatus::unreachable;
  // Everything unreachable: each target is tried once, then nothing is left.
  for (std::size_t k = 0; k < kSegments; ++k) {
    const auto action = explorer.next_action();
    ASSERT_TRUE(action);
    EXPECT_TRUE(refused.insert(action->segment_id).second) << "chosen twice";
    explorer.unreachable(unreachable);
    EXPECT_EQ(explorer.choice_distribution()[action->segment_id], 0.0);
  }
  EXPECT_FALSE(explorer.next_action());
  EXPECT_EQ(explorer.phase(), Phase::needs_observation);
  EXPECT_EQ(explorer.iteration(), 0);  // no interaction happened
}

TEST(Explorer, TooManyUnreachableTargetsGiveUpTheScene) {
  ExplorationOptions options;
  options.max_unreachable_per_scene = 2;
  Explorer explorer = make(spec(), 3, options);
  explorer.observe(observation(0));
  core::Outcome unreachable;
  unreachable.status = core::OutcomeStatus::unreachable;
  explorer.next_action();
  explorer.unreachable(unreachable);
  EXPECT_EQ(explorer.phase(), Phase::ready);
  explorer.next_action();
  explorer.unreachable(unreachable);
  EXPECT_EQ(explorer.phase(), Phase::needs_observation);
}

TEST(Explorer, FailedActionsAreRecordedNotLearnt) {
  Explorer explorer = make();
  explorer.observe(observation(0));
  explorer.next_action();
  core::Outcome failed;
  failed.status = core::OutcomeStatus::failed;
  failed.reason = "planning failed";
  const auto interaction = explorer.outcome(failed, observation(1));
  ASSERT_TRUE(interaction);
  EXPECT_EQ(interaction->iteration, 1);
  EXPECT_FALSE(interaction->sample);
  EXPECT_EQ(interaction->outcome.reason, "planning failed");
  EXPECT_EQ(explorer.model().sample_count(), 0u);
  EXPECT_EQ(explorer.phase(), Phase::needs_observation);
}

class UndecidedDetector : public EffectDetector {
 public:
  Detection detect(const EffectEvidence&) override { return Detection::undecided("screen hidden"); }
};

TEST(Explorer, UndecidedEffectsAreRecordedNotLearnt) {
  Explorer explorer = make(spec(), 1, {}, std::make_unique<UndecidedDetector>());
  explorer.observe(observation(0));
  explorer.next_action();
  const auto interaction = explorer.outcome(core::Outcome{}, observation(1));
  ASSERT_TRUE(interaction);
  EXPECT_FALSE(interaction->sample);
  EXPECT_EQ(interaction->outcome.status, core::OutcomeStatus::executed);
  EXPECT_EQ(interaction->outcome.reason, "effect undecided: screen hidden");
  EXPECT_EQ(explorer.model().sample_count(), 0u);
  EXPECT_EQ(explorer.phase(), Phase::needs_observation);
}

TEST(Explorer, OperatorLabelsWaitForTheAnswer) {
  Explorer explorer = make(spec(), 1, {}, std::make_unique<OperatorDetector>());
  explorer.observe(observation(0));
  const auto action = explorer.next_action();
  EXPECT_FALSE(explorer.outcome(core::Outcome{}, observation(1)));
  EXPECT_EQ(explorer.phase(), Phase::awaiting_label);
  EXPECT_THROW(explorer.next_action(), Error);
  const Interaction interaction = explorer.label(Label::effect);
  EXPECT_EQ(interaction.iteration, 1);
  EXPECT_EQ(interaction.action.segment_id, action->segment_id);
  EXPECT_EQ(interaction.sample->label, Label::effect);
  EXPECT_EQ(interaction.sample->source, core::LabelSource::operator_);
  EXPECT_EQ(explorer.model().sample_count(Label::effect), 1u);
  EXPECT_EQ(explorer.phase(), Phase::needs_observation);
  EXPECT_EQ(explorer.scene().observation.stamp, 0.0);  // maps stay on the scene acted on
}

/// "push" afforded only where the second feature is 0 (segments 0, 3, 6, 9).
cmm::Model push_on_every_third() {
  cmm::Model push(2, classifier());
  for (int k = 0; k < 5; ++k) {
    const Scene s = describe_scripted(observation(100 + k));
    for (std::size_t i = 0; i < kSegments; ++i) {
      push.add(s.features.col(static_cast<Eigen::Index>(i)), i % 3 == 0 ? Label::effect : Label::no_effect);
    }
  }
  return push;
}

AffordanceSpec lift_requiring_push() {
  AffordanceSpec lift = spec();
  lift.name = "lift";
  lift.primitive = core::Primitive::lift;
  lift.requires_ = {"push"};
  return lift;
}

TEST(Explorer, CompositeAffordancesAreFilteredByTheirRequirements) {
  const cmm::Model push = push_on_every_third();
  const AffordanceSpec lift = lift_requiring_push();
  std::vector<Requirement> requirements;
  requirements.push_back({"push", push});
  Explorer explorer = make(lift, 1, {}, std::make_unique<ScriptedDetector>(), std::move(requirements));
  run(explorer, 30);
  // relevance = P(lift) · P(push); choice ∝ u(x)(1 − c(x)) · P(push).
  const Scene& scene = explorer.scene();
  const Eigen::VectorXd p_push = push.evaluate(scene.features).probability;
  const cmm::Scores lift_scores = explorer.model().evaluate(scene.features);
  const Eigen::VectorXd relevance = explorer.relevance();
  EXPECT_TRUE(relevance.isApprox(lift_scores.probability.cwiseProduct(p_push), 1e-12));
  const Eigen::VectorXd weights = lift_scores.choice_weight.cwiseProduct(p_push);
  EXPECT_TRUE(explorer.choice_distribution().isApprox(weights / weights.sum(), 1e-12));
  for (std::size_t i = 0; i < kSegments; ++i) {
    if (i % 3 != 0) {
      EXPECT_LT(relevance[static_cast<Eigen::Index>(i)], 0.1) << i;  // P(push) small
    }
  }
  EXPECT_GT(relevance[9], 0.5);  // pushable and afforded
  EXPECT_EQ(explorer.spec().requires_.size(), 1u);
  // A missing requirement is an error that names it.
  try {
    make(lift);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "affordance lift requires push: no push model was given");
  }
}

TEST(Explorer, SameSeedSameRunOtherSeedOtherRun) {
  Explorer a = make(spec(), 7), b = make(spec(), 7), c = make(spec(), 8);
  const auto ra = run(a, 30), rb = run(b, 30), rc = run(c, 30);
  bool differs = false;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i].action.segment_id, rb[i].action.segment_id);
    differs = differs || ra[i].action.segment_id != rc[i].action.segment_id;
  }
  EXPECT_EQ(a.model().to_json(), b.model().to_json());
  EXPECT_TRUE(differs);
}

TEST(Explorer, RestoredExplorerContinuesIdentically) {
  Explorer uninterrupted = make(spec(2), 21);
  run(uninterrupted, 15);
  const nlohmann::json saved = uninterrupted.state();
  const auto tail = run(uninterrupted, 15, 1000);

  Explorer resumed = make(spec(2), 999);  // another seed: the state carries the generator
  resumed.restore(saved);
  EXPECT_EQ(resumed.phase(), Phase::needs_observation);
  const auto resumed_tail = run(resumed, 15, 1000);
  for (std::size_t i = 0; i < tail.size(); ++i) {
    EXPECT_EQ(resumed_tail[i].iteration, tail[i].iteration);
    EXPECT_EQ(resumed_tail[i].action.segment_id, tail[i].action.segment_id);
  }
  EXPECT_EQ(resumed.model().to_json(), uninterrupted.model().to_json());
  EXPECT_THROW(resumed.restore(nlohmann::json{{"iteration", 3}}), Error);
}

TEST(Explorer, TheBootstrapEndsAfterItsMostInteractionsEvenWithoutEnoughOfAClass) {
  AffordanceSpec s = spec(1000);  // never enough of either class in 30 interactions
  s.bootstrap.max_interactions = 12;
  Explorer explorer = make(s);
  const auto interactions = run(explorer, 30);
  for (const Interaction& i : interactions) EXPECT_EQ(i.bootstrap, i.iteration <= 12) << "iteration " << i.iteration;
  EXPECT_FALSE(explorer.bootstrapping());
}

TEST(Explorer, CoverageSpreadsTheInteractionsOverThePlaces) {
  // Where the paper's choice keeps going back to the few places it is most
  // unsure of, coverage visits more of them and none as often.
  const auto spread = [](bool with_coverage) {
    ExplorationOptions e;
    if (with_coverage) e.coverage = Coverage{0.5, 1.0, 0.1};  // supervoxels lie 1 m apart
    Explorer explorer = make(spec(), 3, e);
    std::map<std::uint32_t, int> counts;
    for (const Interaction& i : run(explorer, 36)) ++counts[i.action.segment_id];
    int most = 0;
    for (const auto& [id, n] : counts) most = std::max(most, n);
    return std::pair<std::size_t, int>(counts.size(), most);
  };
  const auto [paper_places, paper_most] = spread(false);
  const auto [covered_places, covered_most] = spread(true);
  EXPECT_GE(covered_places, paper_places);
  EXPECT_LT(covered_most, paper_most);
  EXPECT_EQ(covered_places, kSegments);
}

TEST(Explorer, APlaceActedOnIsRememberedAcrossARestore) {
  ExplorationOptions e;
  e.coverage = Coverage{0.5, 1.0, 0.1};
  Explorer uninterrupted = make(spec(), 21, e);
  run(uninterrupted, 10);
  const nlohmann::json saved = nlohmann::json::parse(uninterrupted.state().dump());
  EXPECT_EQ(saved["visited"].size(), 10u);
  const auto tail = run(uninterrupted, 10, 1000);
  Explorer resumed = make(spec(), 999, e);
  resumed.restore(saved);
  const auto resumed_tail = run(resumed, 10, 1000);
  for (std::size_t i = 0; i < tail.size(); ++i) EXPECT_EQ(resumed_tail[i].action.segment_id, tail[i].action.segment_id);
  nlohmann::json bad = saved;
  bad["visited"][0] = "here";
  EXPECT_THROW(resumed.restore(bad), Error);
}

TEST(Explorer, RandomStrategyChoosesUniformly) {
  ExplorationOptions options;
  options.strategy = Strategy::random;
  Explorer explorer = make(spec(), 5, options);
  run(explorer, 30);
  const Eigen::VectorXd d = explorer.choice_distribution();
  for (Eigen::Index i = 0; i < d.size(); ++i) EXPECT_NEAR(d[i], 1.0 / kSegments, 1e-12);
}

TEST(Explorer, TheRandomBaselineOfACompositeAffordanceIsFilteredLikeTheCmm) {
  // Only the choice differs from the CMM's: random among what push affords.
  const cmm::Model push = push_on_every_third();
  const AffordanceSpec lift = lift_requiring_push();
  ExplorationOptions options;
  options.strategy = Strategy::random;
  std::vector<Requirement> requirements;
  requirements.push_back({"push", push});
  Explorer explorer = make(lift, 5, options, std::make_unique<ScriptedDetector>(), std::move(requirements));
  const std::vector<Interaction> done = run(explorer, 40);
  const Eigen::VectorXd p_push = push.evaluate(explorer.scene().features).probability;
  EXPECT_TRUE(explorer.choice_distribution().isApprox(p_push / p_push.sum(), 1e-12));
  int on_pushable = 0;
  for (const Interaction& i : done) on_pushable += i.action.segment_id % 3 == 0 ? 1 : 0;
  EXPECT_GE(on_pushable, 36) << "of 40";
}

}  // namespace
}  // namespace affmap::engine::explore

namespace affmap::engine::explore {
namespace {

// Each supervoxel four points of the cloud, the corners of a 5 cm square in a
// plane, except in those in `thick`: two opposite corners 4 cm deeper, so
// that no plane holds them (an object's edge and the table behind it).
SceneDescriber with_thickness(std::set<std::uint32_t> thick) {
  return [thick](core::Observation o) {
    core::Cloud cloud;
    cloud.width = static_cast<std::uint32_t>(4 * kSegments);
    cloud.height = 1;
    Scene scene = describe_scripted(std::move(o));
    for (core::Segment& s : scene.segmentation.segments) {
      s.point_indices.clear();
      for (int k = 0; k < 4; ++k) {
        const float depth = thick.count(s.id) && (k == 1 || k == 2) ? 1.04f : 1.0f;  // no plane holds them
        s.point_indices.push_back(static_cast<std::uint32_t>(cloud.points.size()));
        cloud.points.push_back({float(s.id) + 0.05f * float(k % 2), 0.05f * float(k / 2), depth, 0, 0, 0});
      }
    }
    scene.observation.cloud = std::move(cloud);
    return scene;
  };
}

TEST(Explorer, NoStrategyChoosesASupervoxelThickerThanTheLimit) {
  for (Strategy strategy : {Strategy::cmm, Strategy::random}) {
    ExplorationOptions e;
    e.strategy = strategy;
    e.max_thickness = 0.01;
    Explorer explorer(spec(), e, classifier(), 2, with_thickness({6, 7, 2}), std::make_unique<ScriptedDetector>(), {},
                      3);
    std::set<std::uint32_t> chosen;
    for (const Interaction& i : run(explorer, 60)) chosen.insert(i.action.segment_id);
    EXPECT_EQ(chosen.count(6) + chosen.count(7) + chosen.count(2), 0u);
    EXPECT_GE(chosen.size(), 6u);  // the others are still chosen
    EXPECT_EQ(explorer.choice_distribution()[6], 0.0);
  }
  // When every supervoxel is thick, none is excluded (the scene is not given up).
  ExplorationOptions e;
  e.max_thickness = 0.01;
  std::set<std::uint32_t> all;
  for (std::uint32_t i = 0; i < kSegments; ++i) all.insert(i);
  Explorer explorer(spec(), e, classifier(), 2, with_thickness(all), std::make_unique<ScriptedDetector>(), {}, 3);
  EXPECT_EQ(run(explorer, 5).size(), 5u);
  // Off (0), the thick ones are chosen too.
  Explorer off(spec(), ExplorationOptions{}, classifier(), 2, with_thickness({6, 7, 2}),
               std::make_unique<ScriptedDetector>(), {}, 3);
  std::set<std::uint32_t> chosen;
  for (const Interaction& i : run(off, 60)) chosen.insert(i.action.segment_id);
  EXPECT_GT(chosen.count(6) + chosen.count(7) + chosen.count(2), 0u);
}

TEST(Explorer, ItsScoringScoresAnotherSceneAsObservingItWould) {
  // Lift with its push requirement, coverage and thickness on: every input
  // of the choice counts. The scoring, taken between iterations, must give
  // the next scene exactly the maps observe() gives it, and stay as it was
  // while the explorer learns on.
  for (bool bootstrap : {false, true}) {
    std::vector<Requirement> requirements;
    requirements.push_back({"push", push_on_every_third()});
    AffordanceSpec lift = lift_requiring_push();
    lift.bootstrap.min_per_class = bootstrap ? 50 : 0;
    lift.bootstrap.choice = BootstrapChoice::required;
    ExplorationOptions e;
    e.coverage = Coverage{0.5, 1.0, 0.1};
    e.max_thickness = 0.01;
    Explorer explorer(lift, e, classifier(), 2, with_thickness({6, 7}), std::make_unique<ScriptedDetector>(),
                      std::move(requirements), 4);
    run(explorer, 20);
    const Scoring scoring = explorer.scoring();
    EXPECT_EQ(scoring.samples(), 20u);
    EXPECT_EQ(scoring.spec().name, "lift");
    ASSERT_EQ(scoring.requirements().size(), 1u);
    explorer.observe(observation(100.5));
    const Scoring::Maps maps = scoring.score(explorer.scene());
    EXPECT_EQ(maps.relevance, explorer.relevance()) << bootstrap;  // bit for bit
    EXPECT_EQ(maps.choice, explorer.choice_distribution()) << bootstrap;
    EXPECT_EQ(maps.choice[6], 0.0);  // thick
    ASSERT_EQ(maps.required.size(), 1u);
    EXPECT_EQ(maps.required[0], push_on_every_third().evaluate(explorer.scene().features).probability);
    // Detached: the explorer learns on, the scoring does not.
    const Scene scene = explorer.scene();
    ASSERT_TRUE(explorer.next_action());
    ASSERT_TRUE(explorer.outcome(core::Outcome{}, observation(101.5)));
    run(explorer, 10, 200);
    EXPECT_EQ(scoring.score(scene).relevance, maps.relevance);
    EXPECT_NE(explorer.scoring().score(scene).relevance, maps.relevance);
  }
  // A scene of another dimension is refused, by name.
  Explorer explorer = make();
  core::Observation o = observation(0);
  Scene wrong = describe_scripted(o);
  wrong.features = Eigen::MatrixXf::Zero(3, static_cast<Eigen::Index>(wrong.size()));
  try {
    explorer.scoring().score(wrong);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the model expects 2 values"), std::string::npos) << e.what();
  }
}

// The scripted scene with four points a supervoxel on one plane, except those
// in `tiny`, which keep one valid point (the others missing returns).
SceneDescriber with_tiny(std::set<std::uint32_t> tiny) {
  return [tiny, thick = with_thickness({})](core::Observation o) {
    Scene scene = thick(std::move(o));
    for (const core::Segment& s : scene.segmentation.segments) {
      if (!tiny.count(s.id)) continue;
      for (std::size_t k = 1; k < s.point_indices.size(); ++k) {
        scene.observation.cloud.points[s.point_indices[k]].z = std::numeric_limits<float>::quiet_NaN();
      }
    }
    return scene;
  };
}

TEST(Explorer, NoStrategyChoosesASupervoxelOfTooFewPoints) {
  for (Strategy strategy : {Strategy::cmm, Strategy::random}) {
    ExplorationOptions e;
    e.strategy = strategy;
    e.min_points = 3;
    Explorer explorer(spec(), e, classifier(), 2, with_tiny({8, 9, 1}), std::make_unique<ScriptedDetector>(), {}, 3);
    std::set<std::uint32_t> chosen;
    for (const Interaction& i : run(explorer, 60)) chosen.insert(i.action.segment_id);
    EXPECT_EQ(chosen.count(8) + chosen.count(9) + chosen.count(1), 0u);
    EXPECT_GE(chosen.size(), 6u);
    EXPECT_EQ(explorer.choice_distribution()[9], 0.0);
    EXPECT_EQ(explorer.scoring().score(explorer.scene()).choice, explorer.choice_distribution());
  }
  // Both limits together; every supervoxel too small: none excluded.
  ExplorationOptions e;
  e.min_points = 5;
  e.max_thickness = 0.01;
  Explorer all_small(spec(), e, classifier(), 2, with_tiny({}), std::make_unique<ScriptedDetector>(), {}, 3);
  EXPECT_EQ(run(all_small, 5).size(), 5u);
  // Off (0), the small ones are chosen too.
  Explorer off(spec(), ExplorationOptions{}, classifier(), 2, with_tiny({8, 9, 1}),
               std::make_unique<ScriptedDetector>(), {}, 3);
  std::set<std::uint32_t> chosen;
  for (const Interaction& i : run(off, 60)) chosen.insert(i.action.segment_id);
  EXPECT_GT(chosen.count(8) + chosen.count(9) + chosen.count(1), 0u);
}

// The scripted scene with the camera at the origin: every supervoxel's
// centroid at 1 m, its normal facing the camera, except those in `edge_on`,
// whose normal is square to the camera's ray (a surface seen edge-on).
SceneDescriber with_edge_on(std::set<std::uint32_t> edge_on) {
  return [edge_on](core::Observation o) {
    Scene scene = describe_scripted(std::move(o));
    for (core::Segment& s : scene.segmentation.segments) {
      s.centroid = Eigen::Vector3f(0.1f * float(s.id) - 0.5f, 0.05f, 1.0f);
      const Eigen::Vector3f ray = s.centroid.normalized();
      s.normal = edge_on.count(s.id) ? Eigen::Vector3f(ray.cross(Eigen::Vector3f::UnitY()).normalized()) : Eigen::Vector3f(-ray);
    }
    return scene;
  };
}

TEST(Explorer, NoStrategyChoosesASupervoxelSeenEdgeOn) {
  for (Strategy strategy : {Strategy::cmm, Strategy::random}) {
    ExplorationOptions e;
    e.strategy = strategy;
    e.min_facing = 0.2;
    Explorer explorer(spec(), e, classifier(), 2, with_edge_on({3, 4, 8}), std::make_unique<ScriptedDetector>(), {},
                      3);
    std::set<std::uint32_t> chosen;
    for (const Interaction& i : run(explorer, 60)) chosen.insert(i.action.segment_id);
    EXPECT_EQ(chosen.count(3) + chosen.count(4) + chosen.count(8), 0u);
    EXPECT_GE(chosen.size(), 6u);  // the others are still chosen
    EXPECT_EQ(explorer.choice_distribution()[4], 0.0);
    EXPECT_EQ(explorer.scoring().score(explorer.scene()).choice, explorer.choice_distribution());
  }
  // Every supervoxel edge-on: none excluded (the scene is not given up).
  std::set<std::uint32_t> all;
  for (std::uint32_t i = 0; i < kSegments; ++i) all.insert(i);
  ExplorationOptions e;
  e.min_facing = 0.2;
  Explorer every(spec(), e, classifier(), 2, with_edge_on(all), std::make_unique<ScriptedDetector>(), {}, 3);
  EXPECT_EQ(run(every, 5).size(), 5u);
  // Off (0), the edge-on ones are chosen too.
  Explorer off(spec(), ExplorationOptions{}, classifier(), 2, with_edge_on({3, 4, 8}),
               std::make_unique<ScriptedDetector>(), {}, 3);
  std::set<std::uint32_t> chosen;
  for (const Interaction& i : run(off, 60)) chosen.insert(i.action.segment_id);
  EXPECT_GT(chosen.count(3) + chosen.count(4) + chosen.count(8), 0u);
}

TEST(Explorer, MinFacingIsReadAndChecked) {
  EXPECT_EQ(exploration_from_json(nlohmann::json::parse(R"({"min_facing": 0.2})")).min_facing, 0.2);
  EXPECT_EQ(to_json(ExplorationOptions{})["min_facing"], 0);
  for (const char* bad : {R"({"min_facing": -0.1})", R"({"min_facing": 0.005})", R"({"min_facing": 0.95})"}) {
    try {
      exploration_from_json(nlohmann::json::parse(bad));
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& err) {
      EXPECT_NE(std::string(err.what()).find("exploration option min_facing must be 0 or in [0.01, 0.9]"),
                std::string::npos)
          << err.what();
    }
  }
}

TEST(Explorer, MinPointsIsReadAndChecked) {
  EXPECT_EQ(exploration_from_json(nlohmann::json::parse(R"({"min_points": 20})")).min_points, 20);
  EXPECT_EQ(to_json(ExplorationOptions{})["min_points"], 0);
  for (const char* bad : {R"({"min_points": -1})", R"({"min_points": 2.5})"}) {
    try {
      exploration_from_json(nlohmann::json::parse(bad));
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& err) {
      EXPECT_NE(std::string(err.what()).find("exploration option min_points must be"), std::string::npos) << err.what();
    }
  }
}

TEST(Explorer, MaxThicknessIsReadAndChecked) {
  EXPECT_DOUBLE_EQ(exploration_from_json(nlohmann::json::parse(R"({"max_thickness": 0.01})")).max_thickness, 0.01);
  EXPECT_EQ(to_json(ExplorationOptions{})["max_thickness"], 0.0);
  try {
    exploration_from_json(nlohmann::json::parse(R"({"max_thickness": 0.0001})"));
    ADD_FAILURE() << "accepted";
  } catch (const Error& err) {
    EXPECT_STREQ(err.what(), "exploration option max_thickness must be 0 or in [0.001, 0.5] m, got 0.0001");
  }
}

}  // namespace
}  // namespace affmap::engine::explore
