#pragma once
/// @file
/// The built-in robot: a simulated PR2 with a Kinect v2 on its head, at a
/// scene of composed primitives. The learner only gets observations and
/// outcomes; the ground truth is a separate side door for the metrics.

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "robot/ground_truth.h"
#include "robot/robot.h"
#include "robot/sim/internal/hash.h"
#include "robot/sim/physics.h"
#include "robot/sim/rollout_truth.h"
#include "robot/sim/scene.h"
#include "robot/sim/sim_options.h"
#include "robot/sim/virtual_kinect.h"
#include "robot/sim/world.h"

namespace affmap::robot::sim {

/// Not thread-safe: one run's worker thread owns it — but for next_view(),
/// which another thread may call while it runs.
class SimRobot final : public Robot, public GroundTruth {
 public:
  /// Builds the scene's physics and lets it settle (World).
  /// @throw affmap::Error when the options do not validate or the scene is
  ///        not physically valid (objects interpenetrate, or do not rest
  ///        where the scene puts them)
  SimRobot(Scene scene, const SimOptions& options);

  /// Renders a fresh frame (noise drawn for this frame), then advances the
  /// simulated clock by one frame period. The first frame after an action
  /// shows what the action did; then the experimenter puts back what fell,
  /// left the workspace or was left pinned (Physics::reset), so the next
  /// frame starts the next interaction from a reset scene. gripper_opening: the opening
  /// measured at the end of the last grasp (0 when the last primitive did
  /// not grasp or nothing was held).
  core::Observation observe() override;
  /// Target and normal in the camera frame. Advances the simulated clock by
  /// the motion's duration (and sleeps pacing × that, meanwhile showing the
  /// motion to next_view() as it happened, a frame period of simulated time
  /// apart).
  /// @throw affmap::Error when the target or normal is not finite
  core::Outcome execute(const core::Action& action) override;
  std::string name() const override { return "sim"; }
  /// Advances the simulated clock by `seconds` (the world is at rest: only
  /// the status screen's timer runs) and sleeps pacing × that.
  /// @throw affmap::Error when `seconds` is negative or not finite
  bool wait(double seconds) override;

  /// A paced simulator (pacing > 0) takes the time its motions last: its
  /// camera then streams what it sees meanwhile, for a live map.
  bool streams_views() const override { return options_.pacing > 0.0; }
  /// The newest scene shown during execute() or wait() after view `after`,
  /// rendered on the calling thread with the Kinect's noise of its own
  /// frames (never the run's: what the run observes and learns is the same
  /// with views taken or not). nullopt without pacing or when none came in
  /// time.
  std::optional<View> next_view(std::uint64_t after, double timeout_seconds) override;
  /// The number of the newest scene shown to next_view() (0: none yet):
  /// views of a motion about to start are numbered after it.
  std::uint64_t shown_sequence() const;

  /// push: points where the robot's push moves the object they lie on, in
  /// the scene as it is; lift: points on objects the robot's lift holds;
  /// press: points on button caps that the robot's press switches (all
  /// simulated, rollout_truth.h). A
  /// point belongs to the part nearest to it within 1.5 cm.
  std::vector<std::uint8_t> ground_truth(std::string_view affordance,
                                         const core::Cloud& cloud) const override;

  /// The truth at the robot's own targets (camera frame, with their unit
  /// normals, as Action takes them): one value per target, what the
  /// primitive aimed exactly there does (RolloutTruth::push_at, lift_at;
  /// press: the cap the target lies on). A target belongs to the part
  /// nearest to it within 1.5 cm. For the metrics with
  /// SimOptions::truth_at targets.
  /// @throw affmap::Error on an unknown affordance, or sizes that differ
  std::vector<std::uint8_t> target_truth(std::string_view affordance, const std::vector<Eigen::Vector3f>& targets,
                                         const std::vector<Eigen::Vector3f>& normals) const;
  const SimOptions& options() const { return options_; }

  /// Ground truth too: the index in scene().objects of the object each point
  /// lies on (nearest part within 1.5 cm), -1 for none and missing points.
  std::vector<int> object_labels(const core::Cloud& cloud) const;

  /// Everything that changes while the robot runs — the physics' state
  /// (World::state), the screen, the clocks, the generator, the ground
  /// truth's remembered answers — so that a run resumed from it continues
  /// exactly as the uninterrupted one (same frames, same physics, same
  /// metrics) on the same build.
  nlohmann::json state() const override;
  /// @throw affmap::Error when the state does not fit this robot's scene
  ///        (object names), naming the field
  void restore_state(const nlohmann::json& state) override;

  /// What the ground truth's own rollout of `primitive` aimed at exactly
  /// this point and normal (camera frame) does in the current state, with
  /// no grouping of points: whether a push moves the object the target lies
  /// on by 2 cm, a lift holds something at the top, a press switches a cap.
  /// Empty for a push or a lift aimed at no movable object (the truth's 0).
  /// For diagnosing the truth (`affmap sim sweep`), never for a learner.
  std::optional<bool> truth_at(core::Primitive primitive, const Eigen::Vector3f& target,
                               const Eigen::Vector3f& normal) const;

  /// The simulator's own account of the last execute() (tests, CLI, logs).
  const Effect& last_effect() const { return last_effect_; }
  const Scene& scene() const { return scene_; }
  const World& world() const { return world_; }
  /// Rollouts the ground truth simulated so far.
  std::size_t truth_rollouts() const { return truth_.rollouts(); }
  /// Simulated time, seconds since construction.
  double time() const { return time_; }
  const VirtualKinect& kinect() const { return kinect_; }
  /// Camera optical frame in the world (PR2 base) frame.
  const Eigen::Isometry3f& world_from_camera() const { return kinect_.world_from_camera(); }

 private:
  /// Part nearest to each point (world frame), object -1 for none.
  /// The part each point lies on, remembered for the last cloud asked about
  /// while the world stays as it is (truth and object labels of one frame
  /// share one pass over its 217k points).
  const std::vector<SurfacePoint>& nearest_parts(const core::Cloud& cloud) const;
  /// The same, computed afresh (no memo).
  std::vector<SurfacePoint> parts_of(const core::Cloud& cloud) const;

  Scene scene_;
  SimOptions options_;
  VirtualKinect kinect_;
  World world_;
  Physics physics_;
  /// mutable: answering a question about the truth simulates and remembers.
  mutable RolloutTruth truth_;
  internal::Rng rng_;
  std::uint64_t frame_ = 0;
  /// Bumped whenever the scene may change (an action, a reset, a restore).
  std::uint64_t world_version_ = 0;
  struct NearestMemo {
    const core::Point* data = nullptr;
    std::size_t size = 0;
    std::uint64_t world_version = ~0ULL;
    core::Point first, middle, last;
    std::vector<SurfacePoint> parts;
  };
  mutable NearestMemo nearest_memo_;
  double time_ = 0.0;
  double last_opening_ = 0.0;
  /// An action ran and nobody has looked since: the experimenter's reset
  /// waits for the next observe().
  bool reset_pending_ = false;
  /// Objects the physics diverged on, put back at the next reset.
  std::vector<std::size_t> put_back_;
  Effect last_effect_;

  /// The scene as shown to next_view() at simulated time `time`.
  struct Shown {
    std::uint64_t sequence = 0;  // 0: nothing shown yet
    double time = 0.0;
    Scene scene;
  };
  /// Shows `scene` at `time` to next_view() (the run's thread).
  void show(Scene scene, double time);
  /// Sleeps pacing × `seconds` of simulated time from now, showing the
  /// recorded scenes (simulated seconds since the motion began) at their
  /// times, then `last`.
  void play(std::vector<std::pair<double, Scene>> recorded, double seconds, const Scene& last, double start_time);
  mutable std::mutex shown_mutex_;  // guards shown_ (the run's thread writes, a live-map thread reads)
  std::condition_variable shown_changed_;
  Shown shown_;
};

/// A SimRobot at a scene given by name ("kitchen": configs/scenes/kitchen.json,
/// see scene_file()) or by a path to a scene file.
/// @throw affmap::Error when the scene cannot be loaded or the options do not validate
std::unique_ptr<SimRobot> make_sim_robot(const std::string& scene, const SimOptions& options = {});

}  // namespace affmap::robot::sim
