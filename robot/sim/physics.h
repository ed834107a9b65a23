#pragma once
/// @file
/// The three primitives of the seed paper applied to the simulated world,
/// with simple rigid-body rules (internal/motion.h).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/action.h"
#include "robot/sim/arm_model.h"
#include "robot/sim/internal/hash.h"
#include "robot/sim/physics_options.h"
#include "robot/sim/scene.h"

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
  /// frame, metres) at simulated time `time`; draws its perturbations from
  /// `rng`. Unreachable targets change nothing. What lost its support falls;
  /// nothing is put back (that is reset(), once the robot has looked).
  Effect apply(Scene& scene, core::Primitive primitive, const Eigen::Vector3f& target,
               const Eigen::Vector3f& normal, core::Arm arm, double time,
               internal::Rng& rng) const;

  /// The experimenter between two interactions: puts back what fell, left
  /// the workspace or was left pressed against a fixed object, by the
  /// scene's reset policy. Returns the names of the objects put back.
  std::vector<std::string> reset(Scene& scene, internal::Rng& rng) const;

  const PhysicsOptions& options() const { return options_; }

 private:
  Effect push(Scene& scene, const Eigen::Vector3f& target, const Eigen::Vector3f& normal,
              core::Arm arm, internal::Rng& rng) const;
  Effect press(Scene& scene, const Eigen::Vector3f& target, const Eigen::Vector3f& normal,
               core::Arm arm, double time, internal::Rng& rng) const;
  Effect lift(Scene& scene, const Eigen::Vector3f& target, core::Arm arm,
              internal::Rng& rng) const;
  /// Moves object i by the rest of a stroke of direction d after contact.
  void shove(Scene& scene, int i, const Eigen::Vector3f& contact, const Eigen::Vector2f& d,
             float distance, internal::Rng& rng) const;
  /// Fills duration and arm; returns false (with the outcome set) when no
  /// arm reaches the waypoints.
  bool plan(Effect& effect, core::Arm arm, const Eigen::Vector3f& target,
            const std::vector<Eigen::Vector3f>& waypoints) const;

  PhysicsOptions options_;
  ArmModel arms_;
};

}  // namespace affmap::robot::sim
