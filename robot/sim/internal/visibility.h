#pragma once
/// @file
/// What the robot's Kinect sees of each part of a scene: one frame of the
/// default virtual Kinect (kinect_options.h, with its noise: dark surfaces
/// lose returns), each valid point given to the nearest visible part within
/// 1 cm of it.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "robot/sim/scene.h"

namespace affmap::robot::sim::internal {

/// Pixels per part: out[object][part], for every object of the scene.
std::vector<std::vector<int>> pixels_per_part(const Scene& scene, std::uint64_t seed);

/// Whether the eight corners of a world box project into the default
/// Kinect's image at least `margin` pixels from its borders.
bool in_view(const Eigen::AlignedBox3f& world_box, int margin);

}  // namespace affmap::robot::sim::internal
