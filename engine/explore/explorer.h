#pragma once
/// @file
/// The iteration state machine of one run (DESIGN.md, "The method"). It holds
/// no robot, socket or database: it is fed observations and outcomes and
/// returns actions and labelled interactions, so the same code runs on the
/// simulator, on ROS and in replays, and is tested without a robot.
///
///   observe(scene) ──► next_action() ──► [robot acts] ──► outcome(out, after)
///        ▲                 │  unreachable(out): target excluded, choose again
///        │                 ▼
///        └──── interaction learnt (or awaiting_label until label(answer));
///              the maps are rescored, then a new scene is observed
///
/// The observation `after` serves the detector only: the next iteration
/// starts from a fresh observation, so a scene reset between iterations (the
/// simulator putting objects back, a replay moving to its next recording)
/// never reaches a before/after comparison.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "engine/cmm/model.h"
#include "engine/core/action.h"
#include "engine/core/rng.h"
#include "engine/core/sample.h"
#include "engine/explore/affordance_spec.h"
#include "engine/explore/effect_detector.h"
#include "engine/explore/exploration_options.h"
#include "engine/explore/metrics.h"
#include "engine/explore/scene.h"
#include "engine/explore/scoring.h"

namespace affmap::engine::explore {

enum class Phase {
  needs_observation,  ///< call observe()
  ready,              ///< call next_action()
  acting,             ///< the robot is acting: call outcome() or unreachable()
  awaiting_label      ///< a person must answer: call label()
};
std::string_view to_string(Phase phase);

/// One completed interaction (an iteration of the run).
struct Interaction {
  /// 1-based number of this interaction in the run.
  std::int64_t iteration = 0;
  core::Action action;
  core::Outcome outcome;
  /// The labelled sample; absent when the action failed or the detector could
  /// not decide (recorded, with the reason in outcome.reason, not learnt).
  std::optional<core::Sample> sample;
  /// Chosen during the bootstrap phase.
  bool bootstrap = false;
  /// Probability the choice distribution gave the chosen target.
  double choice_probability = 0.0;
};

/// Wall times of the last iteration's stages, milliseconds.
struct StageTimes {
  double describe_ms = 0, score_ms = 0, choose_ms = 0, detect_ms = 0, learn_ms = 0;
};

class Explorer {
 public:
  /// @param feature_dimension rows of Scene::features (48 for the perception pipeline)
  /// @param describe the perception pipeline (observation → scene)
  /// @param detector decides effects; OperatorDetector for operator labels
  /// @param requirements one model per name in spec.requires_, any order
  /// @param seed of the exploration's generator (the model has its own, options.seed)
  /// @throw affmap::Error on invalid options or a missing/unknown requirement
  Explorer(AffordanceSpec spec, ExplorationOptions exploration, cmm::Options classifier,
           std::size_t feature_dimension, SceneDescriber describe,
           std::unique_ptr<EffectDetector> detector, std::vector<Requirement> requirements,
           std::uint64_t seed);

  Phase phase() const { return phase_; }
  std::int64_t iteration() const { return iteration_; }
  const AffordanceSpec& spec() const { return spec_; }
  const cmm::Model& model() const { return model_; }
  /// True while targets are chosen by the bootstrap rule.
  bool bootstrapping() const;

  /// Takes a new scene: segments and describes it, scores every supervoxel.
  /// Allowed in needs_observation and ready (the scene is then replaced).
  /// @throw affmap::Error in another phase, or from the describer
  void observe(core::Observation observation);

  /// What the effect detector awaits before the robot acts on `observation`
  /// (a status screen still green from the last press), if anything; the
  /// caller lets the robot wait and observes again. Changes nothing here.
  /// @throw affmap::Error from the detector on unusable evidence
  std::optional<Wait> wait_before(const core::Observation& observation) const {
    return detector_->wait_before(observation);
  }

  /// Chooses the target of the next action by the choice distribution
  /// (roulette through the seeded generator), excluding targets found
  /// unreachable in this scene.
  /// @return nullopt when no target is left: observe a new scene
  /// @throw affmap::Error when not ready
  std::optional<core::Action> next_action();

  /// The robot could not reach the last target: it is excluded from this
  /// scene and another may be chosen. After
  /// ExplorationOptions::max_unreachable_per_scene the scene is given up
  /// (phase needs_observation).
  /// @throw affmap::Error when not acting
  void unreachable(const core::Outcome& outcome);

  /// The robot acted (executed or failed) and `after` is what it sees now.
  /// A failed action is recorded without a sample. An executed one is
  /// labelled by the detector from `after` and learnt, and the current
  /// scene's maps are rescored. Then the explorer needs a new observation.
  /// @return the interaction, or nullopt when awaiting an operator's label
  /// @throw affmap::Error when not acting, for an unreachable outcome (use
  ///        unreachable()), or from the detector
  std::optional<Interaction> outcome(const core::Outcome& outcome, core::Observation after);

  /// An operator's answer while awaiting_label: learnt as outcome() learns.
  /// @throw affmap::Error when not awaiting a label
  Interaction label(core::Label answer);

  /// Replaces the classifier (e.g. rebuilt after a relabel) and rescores the scene.
  /// @throw affmap::Error when its dimension differs
  void replace_model(cmm::Model model);

  /// The relevance the current model gives any features (one column each):
  /// P(affordance | x) times the requirements' probabilities, as relevance().
  Eigen::VectorXd score(const Eigen::MatrixXf& features) const;

  /// The current scene and its maps, one value per supervoxel.
  const Scene& scene() const { return scene_; }
  /// P(affordance | x), multiplied by the requirements' probabilities.
  const Eigen::VectorXd& relevance() const { return relevance_; }
  /// The choice distribution (sums to 1 over the allowed targets; 0 for
  /// excluded ones).
  Eigen::VectorXd choice_distribution() const;
  const StageTimes& stage_times() const { return times_; }

  /// This explorer's scoring as it stands, detached (a copy of its models):
  /// scores another scene as observe() would score it now, on any thread.
  Scoring scoring() const;

  /// Quality of the relevance map against per-point truth of the current
  /// scene's cloud (seed paper's soft metrics).
  Quality quality(const std::vector<std::uint8_t>& point_truth) const;

  /// What resuming needs: the model, the generator, the counters, the
  /// places acted on. The scene is not kept: a resumed run observes anew.
  nlohmann::json state() const;
  /// Restores state() output; the explorer then needs an observation.
  /// @throw affmap::Error on a malformed state, leaving the explorer unchanged
  void restore(const nlohmann::json& state);

 private:
  void require_phase(Phase expected, const char* call) const;
  void score();
  Interaction learn(core::Label label, core::LabelSource source);

  AffordanceSpec spec_;
  ExplorationOptions exploration_;
  SceneDescriber describe_;
  std::unique_ptr<EffectDetector> detector_;
  std::vector<Requirement> requirements_;
  cmm::Model model_;
  core::Rng rng_;

  Phase phase_ = Phase::needs_observation;
  std::int64_t iteration_ = 0;
  Scene scene_;
  Eigen::VectorXd relevance_;
  Eigen::VectorXd choice_weights_;
  std::vector<bool> allowed_;
  int unreachable_in_scene_ = 0;
  bool scene_bootstrap_ = false;
  /// Targets of every action executed so far (camera frame): coverage.
  std::vector<Eigen::Vector3f> visited_;

  // The action under way, and what is kept while awaiting a label.
  core::Action action_;
  double action_probability_ = 0.0;
  core::Outcome pending_outcome_;
  std::optional<core::Observation> pending_after_;
  StageTimes times_;
};

}  // namespace affmap::engine::explore
