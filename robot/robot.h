#pragma once
/// @file
/// The robot port: what the run needs from a robot, real or simulated.
/// Adapters: robot/sim (the built-in simulator), robot/ros (a PR2 over
/// ROS1), robot/replay (recorded scenes).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/action.h"
#include "engine/core/observation.h"

namespace affmap::robot {

class Robot {
 public:
  Robot() = default;
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;
  virtual ~Robot() = default;

  /// The current view of the scene: cloud in the camera frame, RGB image,
  /// gripper opening. Blocks until a fresh observation is available.
  /// @throw affmap::Error when the sensors do not answer in time
  virtual core::Observation observe() = 0;

  /// Applies a primitive at a target (camera frame). An unreachable target
  /// or a failed motion is an Outcome, not an exception.
  /// @throw affmap::Error when the robot cannot be commanded at all
  virtual core::Outcome execute(const core::Action& action) = 0;

  /// Lets `seconds` pass with the arms at rest (the world may change: a
  /// status screen turns back), so that the next observe() sees it.
  /// @return false when this robot cannot wait (a recording's next frame is
  ///         not later in time); the caller then acts on what it has
  virtual bool wait(double seconds) {
    (void)seconds;
    return false;
  }

  /// A view of the scene the sensors delivered on their own, between the
  /// run's observations (a camera's stream): for a live map only, never
  /// learnt from (the run learns from observe()'s).
  struct View {
    /// Increases with every view the robot received (1 for the first).
    std::uint64_t sequence = 0;
    /// The cloud in the camera frame (no labels); no image.
    core::Observation observation;
  };

  /// Whether this robot delivers views between observations (next_view()).
  virtual bool streams_views() const { return false; }

  /// The newest view received after the one numbered `after` (0: any),
  /// waiting up to `timeout_seconds` for one. Called from another thread
  /// than observe() and execute(), while they run.
  /// @return nullopt when none came in time or the robot streams none
  /// @throw affmap::Error when the view cannot be read (naming why)
  virtual std::optional<View> next_view(std::uint64_t after, double timeout_seconds) {
    (void)after;
    (void)timeout_seconds;
    return std::nullopt;
  }

  /// A short human-readable name ("sim", "ros", "replay").
  virtual std::string name() const = 0;

  /// What a resumed run needs of the robot to continue exactly as if it had
  /// never stopped (a simulator's world and generators, a replay's position
  /// in its recordings), taken between iterations; an empty object for a
  /// real robot, whose state is the world itself.
  virtual nlohmann::json state() const { return nlohmann::json::object(); }

  /// Takes back a state() of the same kind of robot.
  /// @throw affmap::Error on a state this robot cannot take
  virtual void restore_state(const nlohmann::json& state) { (void)state; }

  /// Asks the robot to abandon the action in flight (an operator stopped
  /// the run): its execute() then returns a failed outcome soon. Called from
  /// another thread than execute(); robots whose actions are instantaneous
  /// (the simulator, replays) ignore it.
  virtual void cancel() {}
};

}  // namespace affmap::robot
