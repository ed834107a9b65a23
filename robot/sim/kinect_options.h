#pragma once
/// @file
/// The virtual Kinect v2: intrinsics, pose on the PR2's head, noise model.

#include <cstdint>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

namespace affmap::robot::sim {

/// Depth noise model (Kinect v2, time of flight), per frame and per pixel:
///  - range: returns outside [min_range, max_range] are missing;
///  - depth noise: z += N(0, σ), σ = depth_sigma_at_1m · z² (1.5 mm at 1 m);
///  - quantisation: z rounded to a multiple of `quantisation`;
///  - flying pixels: where the clean depth jumps by more than `edge_jump`
///    to a 4-neighbour, with probability `flying_probability` the return lies
///    uniformly between the two surfaces (mixed pixel);
///  - grazing angles: missing with probability rising linearly from 0 at
///    `grazing_start_deg` to 1 at `grazing_end_deg` (angle between the ray and
///    the surface normal);
///  - dark surfaces: missing with probability 1 − Y/dark_luminance when the
///    surface's luminance Y (0..1) is below `dark_luminance`;
///  - colour: each channel + a unit-variance triangular draw × colour_sigma.
struct KinectNoise {
  double min_range = 0.5;
  double max_range = 4.5;
  double depth_sigma_at_1m = 0.0015;
  double quantisation = 0.001;
  double edge_jump = 0.03;
  double flying_probability = 0.5;
  double grazing_start_deg = 75.0;
  double grazing_end_deg = 87.0;
  double dark_luminance = 0.12;
  double colour_sigma = 2.0;

  /// A noise-free sensor (tests of the geometry).
  static KinectNoise none();
};

struct KinectOptions {
  /// Resolution, pixels, and pinhole intrinsics of the depth camera (the RGB
  /// image is rendered registered to it, same size). Defaults: Kinect v2.
  int width = 512;
  int height = 424;
  double fx = 365.5;
  double fy = 365.5;
  double cx = 255.5;
  double cy = 211.5;
  /// Optical centre and the point it looks at, world frame, metres (default:
  /// the PR2's head at torso mid-height looking at the table's middle).
  Eigen::Vector3d position{0.0, 0.0, 1.45};
  Eigen::Vector3d look_at{0.62, 0.0, 0.72};
  KinectNoise noise;

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
  /// Camera optical frame (x right, y down, z forward) in the world frame.
  Eigen::Isometry3f world_from_camera() const;
};

/// Reads the fields present over the defaults, then validates. Keys:
/// width, height, fx, fy, cx, cy, position, look_at, noise {…}.
/// @throw affmap::Error on an unknown key, wrong type or out-of-range value
KinectOptions kinect_options_from_json(const nlohmann::json& json);

}  // namespace affmap::robot::sim
