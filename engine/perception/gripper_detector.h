#pragma once
/// @file
/// The gripper detector (DESIGN.md step 7): after closing on an object and
/// lifting, a gripper that is not fully closed holds something — lifted.

#include <optional>

namespace affmap::engine::perception {

struct GripperOptions {
  /// Openings above this (metres, 0 = fully closed) mean an object is held.
  /// Range (0, 0.2].
  double closed_opening = 0.005;
  /// A lift whose gripper stayed more than this below its lift height
  /// (metres, as the arm's joints read it) lifted nothing: the arm stalled
  /// under what it held, which is too heavy or fixed. Range (0, 0.5].
  double max_shortfall = 0.02;

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
};

/// @param opening_after_closing gripper opening, metres, read after the grasp
///        and lift
/// @param shortfall how far below its lift height the gripper stayed,
///        metres, when the robot measured it
/// @return true (lifted) when the opening exceeds options.closed_opening and
///         the shortfall, if measured, is at most options.max_shortfall
/// @throw affmap::Error when the opening or shortfall is negative or not
///        finite, or the options are invalid
bool lifted(double opening_after_closing, std::optional<double> shortfall, const GripperOptions& options = {});

/// lifted() without a measured shortfall.
bool lifted(double opening_after_closing, const GripperOptions& options = {});

}  // namespace affmap::engine::perception
