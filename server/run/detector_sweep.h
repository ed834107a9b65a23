#pragma once
/// @file
/// How a run's effect detector agrees with the simulator's ground truth on
/// one scene (`affmap sim sweep`): the run's primitive applied at every
/// supervoxel of the first frame (of the scene as it loads, or as a stored
/// run left it), each time from that same state, the
/// outcome labelled by the run's own detector from the observations, and
/// the label set beside the supervoxel's truth as the metrics count it (more
/// than half of its points afford it). A researcher checks this on a scene
/// before trusting a learning curve there: where the detector and the truth
/// disagree, the learner is taught what the metrics do not reward.
///
/// The action is the explorer's: the supervoxel's centroid and normal, the
/// arm chosen by the robot. Nothing here reaches a learner.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "engine/core/action.h"
#include "engine/explore/experiment_config.h"

namespace affmap::server {

struct SweepOptions {
  /// The scene: a name in configs/scenes or a scene file (empty: the
  /// config's robot.sim.scene, else the kitchen).
  std::string scene;
  /// Only the supervoxels that lie on these objects (empty: every one).
  std::vector<std::string> objects;
  /// At most this many supervoxels per object, spread over its supervoxel
  /// ids (0: all of them).
  int per_object = 0;
  /// The simulator's state to start from (SimRobot::state(): a stored run's
  /// robot after its last iteration, to check the detector where a run has
  /// taken the scene); null: the scene as it loads.
  nlohmann::json start_state;
};

/// One action of the sweep.
struct SweepRow {
  std::uint32_t segment = 0;
  std::string object;  ///< what most of its points lie on ("" when nothing)
  bool truth = false;
  /// What the truth's own rollout says when aimed at exactly the target
  /// (SimRobot::truth_at), where the truth decides a group of points by one
  /// rollout; empty on no movable object
  std::optional<bool> truth_at_target;
  Eigen::Vector3f target = Eigen::Vector3f::Zero();  ///< camera frame, metres
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  core::Outcome outcome;
  /// The detector's label; empty when it did not decide (or the action was
  /// not executed), with the reason in `undecided`.
  std::optional<bool> detected;
  std::string undecided;
  /// The objects the action moved and how far (the simulator's account:
  /// its origin's displacement, metres).
  std::vector<std::pair<std::string, float>> moved;
};

struct SweepResult {
  std::string affordance;
  std::string scene;  ///< the scene file
  /// The sweep began from SweepOptions::start_state, not the scene as it loads.
  bool from_state = false;
  std::size_t supervoxels = 0;  ///< in the first frame
  std::vector<SweepRow> rows;
};

/// Called after each action with the rows so far and the number planned.
using SweepProgress = std::function<void(const SweepResult&, std::size_t planned)>;

/// @param config the run's preset (affordance, perception, detector, and
///        robot.sim for the simulator's scene and options; the sweep always
///        runs on the simulator, whose truth it needs)
/// @param seed the run's seed: the robot's seed is derived from it as a run's
/// @throw affmap::Error on an object name no supervoxel lies on, or what
///        building the robot throws
SweepResult sweep_detector(const engine::explore::ExperimentConfig& config, std::uint64_t seed,
                           const SweepOptions& options, const SweepProgress& progress = {});

/// Per object: supervoxels tried, executed, truth positives, detected
/// positives, agreement, the two kinds of disagreement, and the agreement
/// with the truth's rollout at the target; then the whole.
std::string sweep_table(const SweepResult& result);

/// One row per action (segment, object, truth, truth_at_target, detected,
/// undecided, outcome, reason, outcome_arm, gripper_opening, shortfall, target, normal,
/// moved: "name:centimetres" separated by spaces).
/// @throw affmap::Error naming the file when it cannot be written
void write_sweep_csv(const std::string& path, const SweepResult& result);

}  // namespace affmap::server
