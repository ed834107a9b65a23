#pragma once
/// @file
/// The gripper detector (DESIGN.md step 7): after closing on an object and
/// lifting, a gripper that is not fully closed holds something — lifted.

namespace affmap::engine::perception {

struct GripperOptions {
  /// Openings above this (metres, 0 = fully closed) mean an object is held.
  /// Range (0, 0.2].
  double closed_opening = 0.005;

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
};

/// @param opening_after_closing gripper opening, metres, read after the grasp
///        and lift
/// @return true (lifted) when the opening exceeds options.closed_opening
/// @throw affmap::Error when the opening is negative or not finite, or the
///        options are invalid
bool lifted(double opening_after_closing, const GripperOptions& options = {});

}  // namespace affmap::engine::perception
