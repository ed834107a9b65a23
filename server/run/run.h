#pragma once
/// @file
/// One run: the only place where a robot, the explorer and the listeners
/// (store, files, broadcast) are wired together. A run is driven one
/// iteration at a time by its owner's thread (the headless CLI, or the
/// server's worker for that run); it is not thread-safe itself.

#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/explore/explorer.h"
#include "engine/explore/metrics.h"
#include "robot/robot.h"

namespace affmap::server {

/// Per-point ground truth of the run's affordance for an observed cloud (the
/// simulator's or a labelled replay's side door), called right after the
/// observation, while the world is as observed, on a thread of its own
/// while the explorer describes the scene (the robot is not called again
/// until it has returned; it may read the robot's world, but not the
/// explorer). Metrics only: the run removes Cloud::labels from the
/// observation before the explorer sees it, so labels never reach the
/// learner or its detectors. An ObjectFunction is called the same way.
/// @param cloud the observed cloud (with its labels, if the robot sent any)
/// @param labels the same labels, for convenience (possibly empty)
using TruthFunction = std::function<std::vector<std::uint8_t>(
    const core::Cloud& cloud, const std::vector<std::uint32_t>& labels)>;

/// Ground truth at the robot's own targets (the simulator's, with
/// SimOptions::truth_at targets): one value per target, what the primitive
/// aimed there does. The run asks it at every supervoxel's centroid and
/// normal (camera frame) once the explorer has segmented the scene, before
/// the robot is called again. Metrics only, as TruthFunction.
using TargetTruthFunction = std::function<std::vector<std::uint8_t>(const std::vector<Eigen::Vector3f>& targets,
                                                                    const std::vector<Eigen::Vector3f>& normals)>;

/// The object each point of an observed cloud lies on, for diagnosis (the
/// simulator's side door): `names[per_point[i]]`, or -1 for none.
struct PointObjects {
  std::vector<std::string> names;
  std::vector<int> per_point;

  /// The name of the object most of these points lie on ("" when none).
  std::string majority(const std::vector<std::uint32_t>& points) const;
};
using ObjectFunction = std::function<PointObjects(const core::Cloud& cloud)>;

/// What one completed iteration produced, as listeners record it.
struct IterationReport {
  engine::explore::Interaction interaction;
  /// Quality of the relevance map (rescored with the updated model) on the
  /// scene acted on; absent without ground truth.
  std::optional<engine::explore::Quality> quality;
  std::size_t samples_effect = 0, samples_no_effect = 0;
  std::size_t components_effect = 0, components_no_effect = 0;
  /// Targets found unreachable before this one was acted on.
  int unreachable_before = 0;
  /// Ground truth of the target supervoxel (majority of its points, or at
  /// its centroid with a target truth), for diagnosing the detector against
  /// the truth; absent without ground truth.
  std::optional<bool> target_truth;
  /// The object the target lies on (simulator only; empty elsewhere).
  std::string target_object;
  engine::explore::StageTimes times;
  /// Robot time: observe and execute, milliseconds.
  double observe_ms = 0, execute_ms = 0;
  /// The metrics' own cost: the ground truth and the objects of the scene
  /// observed (the simulator's rollouts), milliseconds of its own thread,
  /// beside the description: the iteration waits only for what outlasts
  /// describing, scoring and choosing; nothing the robot or the learner needs.
  double truth_ms = 0;
  /// How long the robot waited, before acting, for what the detector awaited
  /// (the status screen back to red), seconds of robot time.
  double waited_seconds = 0;
};

/// Receives every completed iteration before the next action starts (so a
/// store listener makes it durable first).
class RunListener {
 public:
  virtual ~RunListener() = default;
  /// A target was chosen and the robot is about to act on it (once per
  /// target tried: an unreachable one is followed by another choice).
  virtual void on_action(const core::Action& /*action*/, const engine::explore::Explorer& /*explorer*/) {}
  virtual void on_iteration(const IterationReport& report, const engine::explore::Explorer& explorer) = 0;
  /// The run's thread waits for the robot (`waiting` true: an execute() or
  /// a wait() begins; false: it returned): the run computes nothing
  /// meanwhile. Called on the run's thread; must not throw.
  virtual void on_robot(bool waiting) { (void)waiting; }
};

struct RunLimits {
  /// Consecutive scenes with no target left (all unreachable, or empty)
  /// before the run gives up with an error. Range [1, 1000].
  int max_empty_scenes = 20;
  /// The truth (and the metrics against it) is taken at iterations that are
  /// a multiple of this and at `last_iteration` (ExperimentConfig::metrics_every).
  /// Range [1, 100000].
  std::int64_t metrics_every = 1;
  /// The run's last iteration (0: none known).
  std::int64_t last_iteration = 0;
};

class Run {
 public:
  /// @param robot owned; @param explorer owned; @param truth may be empty
  Run(std::unique_ptr<robot::Robot> robot, std::unique_ptr<engine::explore::Explorer> explorer,
      TruthFunction truth, RunLimits limits = {});

  /// Where the objects of each observed scene are known (the simulator), the
  /// run takes them with the truth, for DIR/supervoxels.csv.
  void set_object_source(ObjectFunction objects) { objects_ = std::move(objects); }
  /// Measures against the truth at each supervoxel's centroid (where the
  /// robot aims) instead of the per-point truth: a supervoxel affords when
  /// the primitive aimed at its centroid does. Asked once the scene is
  /// segmented, on the run's thread, not beside the description.
  void set_target_truth(TargetTruthFunction truth) { target_truth_ = std::move(truth); }

  /// Adds a listener (not owned; must outlive the run).
  void add_listener(RunListener* listener) { listeners_.push_back(listener); }

  /// Runs one iteration: observe the scene, choose, act (choosing again on
  /// unreachable targets), observe the result, detect and learn, then tell
  /// the listeners. Robot calls per iteration: one observe() before acting
  /// (and, while the detector awaits something, a wait() and an observe()
  /// per step of the wait, up to its bound), one execute() per target
  /// tried, one observe() after acting.
  /// @return the report, or nullopt when the run now awaits an operator's
  ///         label (call label())
  /// @throw affmap::Error from the robot, the perception or the detector, or
  ///        when no target can be found in RunLimits::max_empty_scenes scenes
  std::optional<IterationReport> step();

  /// The operator's answer while awaiting a label: completes the iteration.
  /// @throw affmap::Error when not awaiting a label
  IterationReport label(core::Label answer);

  bool awaiting_label() const { return explorer_->phase() == engine::explore::Phase::awaiting_label; }
  const engine::explore::Explorer& explorer() const { return *explorer_; }
  engine::explore::Explorer& explorer() { return *explorer_; }
  robot::Robot& robot() { return *robot_; }
  /// Ground truth of the scene the explorer acts on, per point (per
  /// supervoxel with a target truth; empty without a truth source or at an
  /// iteration not measured): for metrics and diagnosis, never for the learner.
  const std::vector<std::uint8_t>& scene_truth() const { return scene_truth_; }
  /// A supervoxel's truth in that scene: the fraction of its points that
  /// afford, or with a target truth 0 or 1 at its centroid (0 without truth).
  double segment_truth(const core::Segment& segment) const;
  /// The fraction of these points of that scene that afford in truth (0
  /// without a truth source or for no points).
  double truth_fraction(const std::vector<std::uint32_t>& points) const;
  /// The objects of that scene's points (empty without an object source).
  const PointObjects& scene_objects() const { return scene_objects_; }

 private:
  IterationReport complete(const engine::explore::Interaction& interaction);
  /// Waits and observes again while the detector awaits something in the
  /// scene, within its bound; the newest observation.
  core::Observation awaited(core::Observation observation);
  /// Takes the truth and the objects of an observed cloud on another thread,
  /// while the explorer describes it (nothing changes the world until the
  /// robot is called again; finish_truth() comes before that).
  void start_truth(const core::Cloud& cloud);
  /// With a target truth: asks it at the explorer's supervoxels (after
  /// finish_truth(), which it calls).
  void take_target_truth();
  /// Whether the truth is taken at this iteration (RunLimits::metrics_every).
  bool measures(std::int64_t iteration) const;
  /// The robot's execute() / wait(), the listeners told around it.
  core::Outcome execute(const core::Action& action);
  bool wait(double seconds);
  /// Waits for start_truth's work into scene_truth_ and scene_objects_.
  /// @throw what the truth or the object source threw
  void finish_truth();

  std::unique_ptr<robot::Robot> robot_;
  std::unique_ptr<engine::explore::Explorer> explorer_;
  TruthFunction truth_;
  TargetTruthFunction target_truth_;
  RunLimits limits_;
  std::vector<RunListener*> listeners_;
  /// Truth of the scene the explorer acts on (per point, or per supervoxel
  /// with target_truth_), taken when observed.
  std::vector<std::uint8_t> scene_truth_;
  /// Whether scene_truth_ was taken for the scene the explorer acts on.
  bool measured_ = false;
  ObjectFunction objects_;
  PointObjects scene_objects_;
  /// start_truth's work, until finish_truth(): its milliseconds.
  std::future<double> pending_truth_;
  double waited_seconds_ = 0;
  int unreachable_ = 0;
  double observe_ms_ = 0, execute_ms_ = 0, truth_ms_ = 0;
};

}  // namespace affmap::server
