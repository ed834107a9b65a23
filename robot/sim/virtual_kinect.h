#pragma once
/// @file
/// A Kinect v2 simulated by ray casting the scene's analytic primitives.

#include <cstdint>
#include <optional>

#include <Eigen/Geometry>

#include "engine/core/cloud.h"
#include "engine/core/image.h"
#include "robot/sim/kinect_options.h"
#include "robot/sim/scene.h"

namespace affmap::robot::sim {

/// One frame: the organised cloud (camera optical frame, metres; missing
/// returns are NaN points that keep their pixel's colour) and the registered
/// RGB image of the same size.
struct Frame {
  core::Cloud cloud;
  core::Image image;
};

class VirtualKinect {
 public:
  /// @throw affmap::Error when the options do not validate
  explicit VirtualKinect(const KinectOptions& options);

  /// Renders the scene as seen at simulated time `time` (the screen's
  /// colour). The noise is a pure function of (seed, frame_index, pixel):
  /// the same arguments give the same frame, bit for bit.
  Frame render(const Scene& scene, double time, std::uint64_t seed,
               std::uint64_t frame_index) const;

  const KinectOptions& options() const { return options_; }
  /// Camera optical frame in the world frame.
  const Eigen::Isometry3f& world_from_camera() const { return world_from_camera_; }
  /// Pixel (column, row) of a point in the camera frame; nullopt behind the
  /// camera or outside the image.
  std::optional<Eigen::Vector2i> project(const Eigen::Vector3f& camera_point) const;

 private:
  KinectOptions options_;
  Eigen::Isometry3f world_from_camera_;
};

}  // namespace affmap::robot::sim
