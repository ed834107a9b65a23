#pragma once
/// @file
/// Orienting normals toward a camera at the origin.

#include <Eigen/Core>

namespace affmap::engine::perception::internal {

/// n normalised and flipped so that it faces a camera at the origin from
/// `at`; −at/|at| when n is not a usable direction.
inline Eigen::Vector3f facing_camera(Eigen::Vector3f n, const Eigen::Vector3f& at) {
  if (!n.allFinite() || n.norm() < 1e-6f) return -at.normalized();
  n.normalize();
  return n.dot(at) > 0.0f ? Eigen::Vector3f(-n) : n;
}

}  // namespace affmap::engine::perception::internal
