#pragma once
/// @file
/// The three primitives of the seed paper performed in the simulated world:
/// the arm's end effector (world.h) follows each primitive's path through
/// force-bounded servos and MuJoCo does the rest — what slides, turns,
/// topples, falls, is carried or stays put.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/action.h"
#include "robot/sim/arm_model.h"
#include "robot/sim/internal/hash.h"
#include "robot/sim/physics_options.h"
#include "robot/sim/scene.h"
#include "robot/sim/world.h"

namespace affmap::robot::sim {

/// What a primitive did. The outcome fields go to the learner; the rest
/// (contact, moved, reset, pressed) is the simulator's own account, for
/// tests, the CLI and logs only.
struct Effect {
  core::Outcome outcome;
  /// Object the fingertip or fingers touched first ("" for none).
  std::string contact;
  /// Objects whose pose changed, with the displacement of their base
  /// (world frame, metres; same order), and those the experimenter put back
  /// after the robot looked at the result (SimRobot: at the first observe()
  /// after the action; empty until then).
  std::vector<std::string> moved;
  std::vector<Eigen::Vector3f> moved_by;
  std::vector<std::string> reset;
  /// Whether a button cap was activated.
  bool pressed = false;
};

/// One line for people: "push executed by the left arm in 5.2 s; touched
/// wooden_cube_2; moved wooden_cube_2 by (+0.085, +0.002, +0.000) m".
std::string to_string(core::Primitive primitive, const Effect& effect);

/// Whether a push takes the surface of unit normal `normal` (world) for a
/// top (|n_z| > 0.7): its tip then travels push_depth below the target.
bool push_is_on_top(const Eigen::Vector3f& normal);

/// Horizontal unit direction of a push stroke at `target` into the surface
/// of unit normal `normal` (world frame): against the normal's horizontal
/// part on a side, away from the robot (the base frame's origin) on a top.
Eigen::Vector2f push_stroke_direction(const Eigen::Vector3f& target, const Eigen::Vector3f& normal);

class Physics {
 public:
  /// @throw affmap::Error when the options do not validate
  explicit Physics(const PhysicsOptions& options);

  /// Applies a primitive at `target` with surface normal `normal` (world
  /// frame, metres) at simulated time `time` (the screen's clock), then lets
  /// the world settle and writes its poses into `scene`. The arm's execution
  /// error is drawn from `rng`. Unreachable targets change nothing. Nothing
  /// is put back (that is reset(), once the robot has looked).
  /// - push: from the approach pose, straight through the target and past
  ///   it by push_travel (less when the arm does not reach that far), then
  ///   up and away; a stroke that stalls (the fingertip held back by more
  ///   than 2 cm for a quarter second: something too heavy, or fixed) ends
  ///   there.
  /// - press: straight down on a top, else horizontally into the surface,
  ///   press_depth past the target and back; a button whose cap travels
  ///   press_activation turns the screen to its active colour.
  /// - lift: the gripper, turned to close across the narrowest side of what
  ///   lies under the target and centred on it (a grasp planner's choice),
  ///   descends open, closes, rises by lift_height, reports the opening its
  ///   fingers hold there, puts the object back down and lets go; it fails
  ///   when the arm cannot rise with what it holds.
  Effect apply(World& world, Scene& scene, core::Primitive primitive, const Eigen::Vector3f& target,
               const Eigen::Vector3f& normal, core::Arm arm, double time, internal::Rng& rng) const;

  /// The experimenter between two interactions: puts back what fell, left
  /// the workspace or was left pressed against a fixed object standing on
  /// the table (within 6 mm of it), by the scene's reset policy, lets the
  /// world settle and writes its poses into `scene`. Returns the names of
  /// the objects put back.
  /// Objects listed in `put_back` are put back too (the physics diverged on them).
  std::vector<std::string> reset(World& world, Scene& scene, internal::Rng& rng,
                                 const std::vector<std::size_t>& put_back = {}) const;

  /// The push stroke of apply() at `target` for the ground truth: from the
  /// approach pose, shortened to what the arm reaches as apply() does (the
  /// whole stroke where no arm reaches), without execution error, stopping as
  /// soon as object `watch` has moved `enough` somewhere (the largest
  /// displacement of its box corners), or at the end of the stroke. Returns
  /// that displacement. `world` is changed (pass a copy).
  double push_displacement(World& world, const Scene& scene, const Eigen::Vector3f& target,
                           const Eigen::Vector3f& normal, std::size_t watch, double enough) const;

  /// The lift of apply() at `target` for the ground truth, without reach
  /// limits: the same grasp and the same rise to the lift height, only
  /// faster through the free space above what stands there. Whether the
  /// fingers still hold something open at the top (the gripper detector's
  /// 5 mm) and the arm rose within 2 cm of its height (apply() calls less a
  /// failure). `world` is changed (pass a copy).
  bool lift_holds(World& world, const Scene& scene, const Eigen::Vector3f& target) const;

  /// The press of apply() at `target` for the ground truth, without reach
  /// limits or execution error: whether a cap travels past its switch point
  /// (the screen would turn green). `world` is changed (pass a copy).
  bool press_activates(World& world, const Scene& scene, const Eigen::Vector3f& target,
                       const Eigen::Vector3f& normal) const;

  const PhysicsOptions& options() const { return options_; }

 private:
  Effect push(World& world, const Scene& scene, const Eigen::Vector3f& target, const Eigen::Vector3f& normal,
              core::Arm arm, internal::Rng* rng) const;
  Effect press(World& world, Scene& scene, const Eigen::Vector3f& target, const Eigen::Vector3f& normal,
               core::Arm arm, double time) const;
  Effect lift(World& world, const Scene& scene, const Eigen::Vector3f& target, core::Arm arm) const;
  /// The press's motion from above the approach point through the target and
  /// back (or, `until_switched`, until a cap switched); the first object
  /// touched into `contact`. Returns when a cap switched (seconds into the
  /// motion), or -1.
  double press_stroke(World& world, const Scene& scene, const Eigen::Vector3f& target, const Eigen::Vector3f& normal,
                      std::string& contact, bool until_switched) const;
  /// Fills duration and arm; returns false (with the outcome set) when no
  /// arm reaches the waypoints.
  bool plan(Effect& effect, core::Arm arm, const Eigen::Vector3f& target,
            const std::vector<Eigen::Vector3f>& waypoints) const;

  PhysicsOptions options_;
  ArmModel arms_;
};

}  // namespace affmap::robot::sim
