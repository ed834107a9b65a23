#include "engine/perception/internal/voxel_normals.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Geometry>

#include "engine/perception/internal/parallel.h"

namespace affmap::engine::perception::internal {
namespace {

/// Raw moments 1, x, y, z, xx, xy, xz, yy, yz, zz of positions about an origin.
using Moments = std::array<double, 10>;

void add_point(Moments& m, const Eigen::Vector3d& p) {
  m[0] += 1.0;
  m[1] += p.x(), m[2] += p.y(), m[3] += p.z();
  m[4] += p.x() * p.x(), m[5] += p.x() * p.y(), m[6] += p.x() * p.z();
  m[7] += p.y() * p.y(), m[8] += p.y() * p.z(), m[9] += p.z() * p.z();
}

void add(Moments& m, const Moments& o) {
  for (std::size_t k = 0; k < m.size(); ++k) m[k] += o[k];
}

/// Eigenvector of the smallest eigenvalue of a symmetric 3 × 3 matrix:
/// the eigenvalues from the trigonometric solution of the characteristic
/// cubic, the vector as the longest cross product of two rows of A − λ₀I.
/// @return false when the two smallest eigenvalues are (near) zero or equal
bool smallest_eigenvector(Eigen::Matrix3d a, Eigen::Vector3d& out) {
  const double scale = a.cwiseAbs().maxCoeff();
  if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  a /= scale;
  const double m = a.trace() / 3.0;
  Eigen::Matrix3d b = a - m * Eigen::Matrix3d::Identity();
  const double p = std::max(b.squaredNorm() / 6.0, 0.0);
  if (!(p > 0.0)) return false;
  const double sp = std::sqrt(p);
  const double det = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1)) -
                     b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0)) +
                     b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
  const double r = std::clamp(det / (2.0 * p * sp), -1.0, 1.0);
  const double phi = std::acos(r) / 3.0;
  constexpr double kThird = 2.0943951023931954923;  // 2π/3
  const double largest = m + 2.0 * sp * std::cos(phi), smallest = m + 2.0 * sp * std::cos(phi + kThird);
  const double middle = 3.0 * m - largest - smallest;
  if (!(middle - smallest > 1e-12 * largest) || !(middle > 1e-12 * largest)) return false;
  a.diagonal().array() -= smallest;
  const Eigen::Vector3d r0 = a.row(0).transpose(), r1 = a.row(1).transpose(), r2 = a.row(2).transpose();
  const Eigen::Vector3d c[3] = {r0.cross(r1), r0.cross(r2), r1.cross(r2)};
  int best = 0;
  for (int k = 1; k < 3; ++k) {
    if (c[k].squaredNorm() > c[best].squaredNorm()) best = k;
  }
  const double norm = c[best].norm();
  if (!(norm > 0.0)) return false;
  out = c[best] / norm;
  return true;
}

/// The plane normal of the moments, toward the camera at the origin from
/// `at`; −at/|at| when the points span no plane.
Eigen::Vector3f plane_normal(const Moments& m, const Eigen::Vector3f& at) {
  const double n = m[0];
  const Eigen::Vector3d mean(m[1] / n, m[2] / n, m[3] / n);
  Eigen::Matrix3d cov;
  cov << m[4] / n, m[5] / n, m[6] / n, m[5] / n, m[7] / n, m[8] / n, m[6] / n, m[8] / n, m[9] / n;
  cov -= mean * mean.transpose();
  Eigen::Vector3d normal;
  if (!smallest_eigenvector(cov, normal)) return -at.normalized();
  Eigen::Vector3f out = normal.cast<float>().normalized();
  return out.dot(at) > 0.0f ? Eigen::Vector3f(-out) : out;
}

}  // namespace

void voxel_normals(OrganisedVoxels& voxels, int threads) {
  const std::size_t n = voxels.size();
  voxels.normal.assign(n, Eigen::Vector3f::Zero());
  if (n == 0) return;
  const Eigen::Vector3d origin = voxels.xyz[0].cast<double>();
  auto position = [&](std::uint32_t v) { return Eigen::Vector3d(voxels.xyz[v].cast<double>() - origin); };
  const std::uint32_t* begin = voxels.neighbour_begin.data();
  const std::uint32_t* neighbours = voxels.neighbours.data();
  // walk[u]: u itself plus u's closed neighbourhood (u and its neighbours) —
  // what each u of v's closed neighbourhood adds to v's list.
  // Kept per calling thread; the workers reach it through this reference.
  thread_local std::vector<Moments> walk_storage;
  std::vector<Moments>& walk = walk_storage;
  walk.resize(n);
  parallel_for(n, threads, [&] {
    return [&](std::size_t u) {
      Moments m{};
      add_point(m, position(static_cast<std::uint32_t>(u)));
      add_point(m, position(static_cast<std::uint32_t>(u)));
      for (std::uint32_t e = begin[u]; e < begin[u + 1]; ++e) add_point(m, position(neighbours[e]));
      walk[u] = m;
    };
  });
  parallel_for(n, threads, [&] {
    return [&](std::size_t v) {
      Moments m{};
      add_point(m, position(static_cast<std::uint32_t>(v)));
      add(m, walk[v]);
      for (std::uint32_t e = begin[v]; e < begin[v + 1]; ++e) add(m, walk[neighbours[e]]);
      voxels.normal[v] = plane_normal(m, voxels.xyz[v]);
    };
  });
}

}  // namespace affmap::engine::perception::internal
