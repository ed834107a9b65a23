#pragma once
/// @file
/// How a scene is scored: the relevance map and the choice distribution
/// (DESIGN.md steps 4–5). The Explorer scores its own scene with these
/// functions; a Scoring is the same rule detached from the explorer, taken
/// between iterations, that scores any other scene as the explorer would if
/// it observed it then (the server's live relevance map between actions).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/cmm/model.h"
#include "engine/explore/affordance_spec.h"
#include "engine/explore/exploration_options.h"
#include "engine/explore/scene.h"

namespace affmap::engine::explore {

/// A required affordance (composite affordances): its name and the model
/// that scores it, e.g. the push model of a finished push run for lift.
struct Requirement {
  std::string name;
  cmm::Model model;
};

/// What decides the choice weights besides the models.
struct ChoiceRule {
  Strategy strategy = Strategy::cmm;
  /// The scene is scored during the bootstrap phase...
  bool bootstrap = false;
  /// ...which draws this way.
  BootstrapChoice bootstrap_choice = BootstrapChoice::uniform;
  Coverage coverage;
  /// ExplorationOptions::density.
  double density = 0.0;
  /// ExplorationOptions::novelty.
  double novelty = 0.0;
};

/// The density of the scene around each supervoxel (ExplorationOptions::density):
/// the mean of exp(−‖f(x) − f(s)‖² / h²) over the supervoxels s, each weighted by
/// `weights` (their requirements' probability), h² the median squared distance
/// between features; divided by its largest value. Ones when the scene has
/// fewer than two supervoxels or every weight is 0.
Eigen::VectorXd feature_density(const Eigen::MatrixXf& features, const Eigen::VectorXd& weights);

/// The novelty of each supervoxel (ExplorationOptions::novelty): min(d² / h², 1),
/// d² the squared distance from its feature to the closest of `learnt`, h²
/// the median squared distance between the scene's features. Ones when
/// nothing was learnt yet or the scene has fewer than two supervoxels.
Eigen::VectorXd feature_novelty(const Eigen::MatrixXf& features, const std::vector<core::Feature>& learnt);

/// The choice rule of an affordance explored with these options, in or out
/// of its bootstrap.
ChoiceRule choice_rule(const AffordanceSpec& spec, const ExplorationOptions& exploration, bool bootstrap);

/// A scene's scores, one value per supervoxel.
struct SceneScores {
  /// P(affordance | x) times the requirements' probabilities.
  Eigen::VectorXd relevance;
  /// The choice weights before any supervoxel is excluded.
  Eigen::VectorXd choice_weights;
  /// Each requirement's probability, in the requirements' order.
  std::vector<Eigen::VectorXd> required;
};

/// Scores a scene's features.
/// @param visited targets acted on so far (coverage), the scene's frame
SceneScores score_scene(const Scene& scene, const cmm::Model& model, const std::vector<Requirement>& requirements,
                        const ChoiceRule& rule, const std::vector<Eigen::Vector3f>& visited);

/// Which supervoxels may be chosen by their shape: no thicker than
/// ExplorationOptions::max_thickness, with at least min_points valid points,
/// facing the camera at least min_facing (each test off at 0); all when none
/// would be left.
std::vector<bool> surfaces(const Scene& scene, const ExplorationOptions& exploration);

/// The choice distribution: the weights over the allowed supervoxels,
/// summing to 1 (uniform over them when every allowed weight is 0; all zero
/// when nothing is allowed).
Eigen::VectorXd choice_distribution(const Eigen::VectorXd& weights, const std::vector<bool>& allowed);

/// An explorer's scoring as of when it was taken (Explorer::scoring()): its
/// classifier and requirements, the choice rule it would apply to a scene
/// observed now, the places acted on. Immutable, so it may be used on any
/// thread while the explorer goes on; what it returns never reaches the
/// explorer.
class Scoring {
 public:
  Scoring(AffordanceSpec spec, ExplorationOptions exploration, cmm::Model model,
          std::vector<Requirement> requirements, bool bootstrap, std::vector<Eigen::Vector3f> visited);

  /// The maps of a scene: what Explorer::relevance() and
  /// Explorer::choice_distribution() would be had the explorer observed it
  /// (no target found unreachable in it yet).
  struct Maps {
    Eigen::VectorXd relevance, choice;
    /// Each requirement's probability, in requirements()' order.
    std::vector<Eigen::VectorXd> required;
  };
  /// @throw affmap::Error when the scene's features do not have the model's dimension
  Maps score(const Scene& scene) const;

  const AffordanceSpec& spec() const { return spec_; }
  const std::vector<Requirement>& requirements() const { return requirements_; }
  /// Samples the classifier had learnt from when this was taken.
  std::size_t samples() const;

 private:
  AffordanceSpec spec_;
  ExplorationOptions exploration_;
  cmm::Model model_;
  std::vector<Requirement> requirements_;
  ChoiceRule rule_;
  std::vector<Eigen::Vector3f> visited_;
};

}  // namespace affmap::engine::explore
