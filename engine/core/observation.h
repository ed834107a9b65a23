#pragma once
/// @file
/// What the robot's sensors return at one moment.

#include <optional>

#include "engine/core/cloud.h"
#include "engine/core/image.h"

namespace affmap::core {

struct Observation {
  /// RGB-D cloud in the camera frame (organised when the sensor is).
  Cloud cloud;
  /// The camera's RGB image (for the screen-colour detector), when available.
  std::optional<Image> rgb;
  /// Gripper opening in metres (0 = fully closed), when available.
  std::optional<double> gripper_opening;
  /// Acquisition time, seconds (robot clock; monotonic within a run).
  double stamp = 0.0;
};

}  // namespace affmap::core
