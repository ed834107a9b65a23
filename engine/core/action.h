#pragma once
/// @file
/// What the engine asks the robot to do, and what came of it.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace affmap::core {

/// The action primitives of the seed paper.
enum class Primitive { push, press, lift };
std::string_view to_string(Primitive primitive);
/// @throw affmap::Error naming the text when it is not push, press or lift
Primitive parse_primitive(std::string_view text);

/// Which arm; `automatic` lets the robot choose (the seed paper: the arm on
/// the target's side).
enum class Arm { automatic, left, right };
std::string_view to_string(Arm arm);
/// @throw affmap::Error naming the text when it is not automatic, left or right
Arm parse_arm(std::string_view text);

struct Action {
  Primitive primitive = Primitive::push;
  /// Target point and the surface's unit normal there, metres, camera frame.
  Eigen::Vector3f target = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  Arm arm = Arm::automatic;
  /// The supervoxel the target was chosen on (its id in the observation).
  std::uint32_t segment_id = 0;
};

enum class OutcomeStatus { executed, unreachable, failed };
std::string_view to_string(OutcomeStatus status);
/// @throw affmap::Error naming the text otherwise
OutcomeStatus parse_outcome_status(std::string_view text);

struct Outcome {
  OutcomeStatus status = OutcomeStatus::executed;
  /// Why it was unreachable or failed; empty when executed.
  std::string reason;
  /// The arm that moved (automatic when none did).
  Arm arm = Arm::automatic;
  /// Gripper opening in metres after the primitive's grasp (lift), if any.
  std::optional<double> gripper_opening;
  /// How far the end effector stayed short of where the primitive's motion
  /// was to take it, metres, as the arm's joints read it (lift: below its
  /// lift height, when the arm stalled under what it held); absent when the
  /// robot did not measure it.
  std::optional<double> shortfall;
  /// Duration of the execution, seconds (robot clock).
  double duration = 0.0;
};

}  // namespace affmap::core
