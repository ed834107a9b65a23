#pragma once
/// @file
/// Orienting normals toward a camera at the origin.

#include <Eigen/Core>

namespace affmap::engine::perception::internal {

/// n normalised and flipped so that it faces a camera at the origin from
/// `at`; −at/|at| when n is not a usable direction.
/// n normalised as PCL normalises the Eigen::Vector4f it keeps a normal in
/// (4th lane 0: its squared norm sums (x² + z²) + (y² + 0), as SSE does),
/// so that a normal computed as PCL computes it has PCL's bits; n when it
/// is zero.
inline Eigen::Vector3f normalised_as_pcl(const Eigen::Vector3f& n) {
  Eigen::Vector4f v(n.x(), n.y(), n.z(), 0.0f);
  v.normalize();
  return v.head<3>();
}

inline Eigen::Vector3f facing_camera(Eigen::Vector3f n, const Eigen::Vector3f& at) {
  if (!n.allFinite() || n.norm() < 1e-6f) return -at.normalized();
  n.normalize();
  return n.dot(at) > 0.0f ? Eigen::Vector3f(-n) : n;
}

}  // namespace affmap::engine::perception::internal
