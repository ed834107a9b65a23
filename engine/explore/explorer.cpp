#include "engine/explore/explorer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/explore/choice.h"

namespace affmap::engine::explore {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::vector<Requirement> order_requirements(const AffordanceSpec& spec,
                                            std::vector<Requirement> given,
                                            std::size_t dimension) {
  std::vector<Requirement> ordered;
  for (const std::string& name : spec.requires_) {
    auto it = std::find_if(given.begin(), given.end(),
                           [&](const Requirement& r) { return r.name == name; });
    if (it == given.end()) {
      throw Error("affordance " + spec.name + " requires " + name + ": no " + name +
                  " model was given");
    }
    if (it->model.dimension() != dimension) {
      throw Error("the " + name + " model has dimension " + std::to_string(it->model.dimension()) +
                  ", the features have " + std::to_string(dimension));
    }
    ordered.push_back(std::move(*it));
    given.erase(it);
  }
  if (!given.empty()) {
    throw Error("a " + given.front().name + " model was given but affordance " + spec.name +
                " does not require it");
  }
  return ordered;
}

}  // namespace

std::string_view to_string(Phase phase) {
  switch (phase) {
    case Phase::needs_observation: return "needs_observation";
    case Phase::ready: return "ready";
    case Phase::acting: return "acting";
    case Phase::awaiting_label: return "awaiting_label";
  }
  return "needs_observation";
}

Explorer::Explorer(AffordanceSpec spec, ExplorationOptions exploration, cmm::Options classifier,
                   std::size_t feature_dimension, SceneDescriber describe,
                   std::unique_ptr<EffectDetector> detector, std::vector<Requirement> requirements,
                   std::uint64_t seed)
    : spec_(std::move(spec)),
      exploration_(exploration),
      describe_(std::move(describe)),
      detector_(std::move(detector)),
      model_(feature_dimension, classifier),
      rng_(seed) {
  spec_.validate();
  exploration_.validate();
  AFFMAP_CHECK(describe_ && detector_);
  requirements_ = order_requirements(spec_, std::move(requirements), feature_dimension);
}

bool Explorer::bootstrapping() const {
  const auto n = static_cast<std::size_t>(spec_.bootstrap.min_per_class);
  if (spec_.bootstrap.max_interactions > 0 && iteration_ >= spec_.bootstrap.max_interactions) return false;
  return n > 0 && (model_.sample_count(core::Label::effect) < n ||
                   model_.sample_count(core::Label::no_effect) < n);
}

void Explorer::require_phase(Phase expected, const char* call) const {
  if (phase_ != expected) {
    throw Error(std::string(call) + " needs the explorer to be " + std::string(to_string(expected)) +
                ", it is " + std::string(to_string(phase_)));
  }
}

void Explorer::observe(core::Observation observation) {
  if (phase_ != Phase::needs_observation && phase_ != Phase::ready) {
    require_phase(Phase::needs_observation, "observe()");
  }
  const auto start = Clock::now();
  Scene scene = describe_(std::move(observation));
  if (static_cast<std::size_t>(scene.features.rows()) != model_.dimension() ||
      static_cast<std::size_t>(scene.features.cols()) != scene.size()) {
    throw Error("the scene has " + std::to_string(scene.features.cols()) + " features of " +
                std::to_string(scene.features.rows()) + " values for " +
                std::to_string(scene.size()) + " segments; the model expects " +
                std::to_string(model_.dimension()) + " values");
  }
  times_.describe_ms = ms_since(start);
  scene_ = std::move(scene);
  allowed_ = surfaces(scene_, exploration_);
  unreachable_in_scene_ = 0;
  scene_bootstrap_ = bootstrapping();
  score();
  phase_ = Phase::ready;
}

void Explorer::score() {
  const auto start = Clock::now();
  SceneScores scores =
      score_scene(scene_, model_, requirements_, choice_rule(spec_, exploration_, scene_bootstrap_), visited_);
  relevance_ = std::move(scores.relevance);
  choice_weights_ = std::move(scores.choice_weights);
  times_.score_ms = ms_since(start);
}

Scoring Explorer::scoring() const {
  return Scoring(spec_, exploration_, model_, requirements_, bootstrapping(), visited_);
}

Eigen::VectorXd Explorer::score(const Eigen::MatrixXf& features) const {
  Eigen::VectorXd p = model_.evaluate(features).probability;
  for (const Requirement& r : requirements_) p.array() *= r.model.evaluate(features).probability.array();
  return p;
}

Eigen::VectorXd Explorer::choice_distribution() const {
  return explore::choice_distribution(choice_weights_, allowed_);
}

std::optional<core::Action> Explorer::next_action() {
  require_phase(Phase::ready, "next_action()");
  const auto start = Clock::now();
  const bool uniform = (exploration_.strategy == Strategy::random && requirements_.empty()) ||
                       (scene_bootstrap_ && spec_.bootstrap.choice == BootstrapChoice::uniform &&
                        exploration_.novelty == 0.0);
  const std::optional<std::size_t> pick =
      uniform ? uniform_choice(allowed_, rng_) : roulette(choice_weights_, allowed_, rng_);
  times_.choose_ms = ms_since(start);
  if (!pick) {
    phase_ = Phase::needs_observation;
    return std::nullopt;
  }
  action_probability_ = choice_distribution()[static_cast<Eigen::Index>(*pick)];
  const core::Segment& target = scene_.segmentation.segments[*pick];
  action_ = core::Action{spec_.primitive, target.centroid, target.normal, core::Arm::automatic,
                         target.id};
  phase_ = Phase::acting;
  return action_;
}

void Explorer::unreachable(const core::Outcome& outcome) {
  require_phase(Phase::acting, "unreachable()");
  (void)outcome;
  allowed_[action_.segment_id] = false;
  ++unreachable_in_scene_;
  phase_ = unreachable_in_scene_ >= exploration_.max_unreachable_per_scene
               ? Phase::needs_observation
               : Phase::ready;
}

std::optional<Interaction> Explorer::outcome(const core::Outcome& outcome, core::Observation after) {
  require_phase(Phase::acting, "outcome()");
  if (outcome.status == core::OutcomeStatus::unreachable) {
    throw Error("outcome(): an unreachable target goes to unreachable(), not outcome()");
  }
  pending_outcome_ = outcome;
  visited_.push_back(action_.target);  // the robot acted there, whatever came of it
  if (outcome.status == core::OutcomeStatus::failed) {
    Interaction interaction{++iteration_, action_, outcome, std::nullopt, scene_bootstrap_,
                            action_probability_};
    phase_ = Phase::needs_observation;
    return interaction;
  }
  const auto start = Clock::now();
  const EffectEvidence evidence{scene_, scene_.segmentation.segments[action_.segment_id], action_,
                                outcome, after};
  const Detection detection = detector_->detect(evidence);
  times_.detect_ms = ms_since(start);
  switch (detection.kind) {
    case Detection::Kind::ask_operator:
      pending_after_ = std::move(after);
      phase_ = Phase::awaiting_label;
      return std::nullopt;
    case Detection::Kind::undecided: {
      Interaction interaction{++iteration_, action_, outcome, std::nullopt, scene_bootstrap_,
                              action_probability_};
      interaction.outcome.reason = "effect undecided: " + detection.reason;
      phase_ = Phase::needs_observation;
      return interaction;
    }
    case Detection::Kind::labelled:
      break;
  }
  pending_after_ = std::move(after);
  return learn(detection.label,
               scene_bootstrap_ ? core::LabelSource::bootstrap : core::LabelSource::detector);
}

Interaction Explorer::label(core::Label answer) {
  require_phase(Phase::awaiting_label, "label()");
  return learn(answer, core::LabelSource::operator_);
}

Interaction Explorer::learn(core::Label label, core::LabelSource source) {
  const auto start = Clock::now();
  core::Sample sample{scene_.features.col(action_.segment_id), label, source, iteration_ + 1};
  model_.add(sample.feature, label);
  times_.learn_ms = ms_since(start);
  Interaction interaction{++iteration_, action_, pending_outcome_, std::move(sample),
                          scene_bootstrap_, action_probability_};
  pending_after_.reset();
  // The maps of this scene under the updated model (what metrics and the
  // dashboard show); the next iteration observes a new scene.
  score();
  phase_ = Phase::needs_observation;
  return interaction;
}

void Explorer::replace_model(cmm::Model model) {
  if (model.dimension() != model_.dimension()) {
    throw Error("replacement model has dimension " + std::to_string(model.dimension()) +
                ", expected " + std::to_string(model_.dimension()));
  }
  model_ = std::move(model);
  if (phase_ != Phase::needs_observation) {
    scene_bootstrap_ = bootstrapping();
    score();
  }
}

Quality Explorer::quality(const std::vector<std::uint8_t>& point_truth) const {
  return soft_quality(relevance_, segment_truth(scene_.segmentation, point_truth));
}

nlohmann::json Explorer::state() const {
  nlohmann::json visited = nlohmann::json::array();
  for (const Eigen::Vector3f& v : visited_) visited.push_back({v.x(), v.y(), v.z()});
  return {{"iteration", iteration_}, {"rng", rng_.state()}, {"model", model_.to_json()}, {"visited", visited}};
}

void Explorer::restore(const nlohmann::json& state) {
  if (!state.is_object() || !state.contains("iteration") || !state.contains("rng") ||
      !state.contains("model")) {
    throw Error("explorer state must be an object with iteration, rng and model");
  }
  if (!state["iteration"].is_number_integer() || state["iteration"].get<long long>() < 0) {
    throw Error("explorer state: iteration must be a non-negative integer");
  }
  if (!state["rng"].is_string()) throw Error("explorer state: rng must be a string");
  cmm::Model model = cmm::Model::from_json(state["model"]);
  if (model.dimension() != model_.dimension()) {
    throw Error("explorer state: the model has dimension " + std::to_string(model.dimension()) +
                ", expected " + std::to_string(model_.dimension()));
  }
  core::Rng rng = rng_;
  rng.set_state(state["rng"].get<std::string>());
  // States written before coverage existed have no places acted on.
  std::vector<Eigen::Vector3f> visited;
  if (state.contains("visited")) {
    const nlohmann::json& list = state["visited"];
    if (!list.is_array()) throw Error("explorer state: visited must be a list of [x, y, z]");
    for (const nlohmann::json& v : list) {
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
        throw Error("explorer state: visited must be a list of [x, y, z]");
      }
      visited.emplace_back(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
    }
  }
  model_ = std::move(model);
  visited_ = std::move(visited);
  rng_ = rng;
  iteration_ = state["iteration"].get<std::int64_t>();
  pending_after_.reset();
  phase_ = Phase::needs_observation;
}

}  // namespace affmap::engine::explore
