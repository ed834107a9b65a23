#include "engine/perception/internal/voxel_normals.h"

#include <algorithm>
#include <array>
#include <limits>

#include <Eigen/Core>
#ifdef __SSE2__
#include <emmintrin.h>
#endif
#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>

#include "engine/perception/internal/parallel.h"

namespace affmap::engine::perception::internal {
namespace {

/// Rank of a key offset in PCL's neighbour search (computeNeighbors: dx,
/// then dy, then dz, each from −1 to 1).
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

int pcl_rank(const Eigen::Vector3i& offset) { return 9 * (offset.x() + 1) + 3 * (offset.y() + 1) + (offset.z() + 1); }

/// pcl::computeMeanAndCovarianceMatrix's sums (dense cloud), in its float
/// operations and its order: shifted by the first position K, accu[0..8] +=
/// xx, xy, xz, yy, yz, zz, x, y, z point by point. With SSE the nine running
/// sums sit in the lanes of three registers, each lane doing exactly the
/// scalar code's operations (x·1 is x).
class Moments {
 public:
  explicit Moments(const float* k) {
#ifdef __SSE2__
    k_ = _mm_load_ps(k);
#else
    k_[0] = k[0], k_[1] = k[1], k_[2] = k[2];
#endif
  }
  /// p: x, y, z and a 4th float, 16-byte aligned.
  void add(const float* p) {
#ifdef __SSE2__
    const __m128 d = _mm_sub_ps(_mm_load_ps(p), k_);
    // [xx, xy, xz, yy], [yz, zz, x, y], [x, y, z, -]
    a_ = _mm_add_ps(a_, _mm_mul_ps(_mm_shuffle_ps(d, d, _MM_SHUFFLE(1, 0, 0, 0)),
                                   _mm_shuffle_ps(d, d, _MM_SHUFFLE(1, 2, 1, 0))));
    b_ = _mm_add_ps(b_, _mm_mul_ps(_mm_shuffle_ps(d, d, _MM_SHUFFLE(1, 0, 2, 1)),
                                   _mm_shuffle_ps(d, ones_, _MM_SHUFFLE(0, 0, 2, 2))));
    c_ = _mm_add_ps(c_, d);
#else
    const float x = p[0] - k_[0], y = p[1] - k_[1], z = p[2] - k_[2];
    accu_[0] += x * x, accu_[1] += x * y, accu_[2] += x * z, accu_[3] += y * y, accu_[4] += y * z;
    accu_[5] += z * z, accu_[6] += x, accu_[7] += y, accu_[8] += z;
#endif
    ++count_;
  }
  /// accu[0..8].
  void sums(float (&out)[9]) const {
#ifdef __SSE2__
    alignas(16) float a[4], b[4], c[4];
    _mm_store_ps(a, a_), _mm_store_ps(b, b_), _mm_store_ps(c, c_);
    for (int i = 0; i < 4; ++i) out[i] = a[i], out[4 + i] = b[i];
    out[8] = c[2];
#else
    for (int i = 0; i < 9; ++i) out[i] = accu_[i];
#endif
  }
  std::size_t count() const { return count_; }

 private:
#ifdef __SSE2__
  __m128 k_, a_ = _mm_setzero_ps(), b_ = _mm_setzero_ps(), c_ = _mm_setzero_ps(), ones_ = _mm_set1_ps(1.0f);
#else
  float k_[3];
  float accu_[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
#endif
  std::size_t count_ = 0;
};

}  // namespace

void voxel_normals(OrganisedVoxels& voxels, int threads) {
  const std::size_t n = voxels.size();
  voxels.normal.assign(n, Eigen::Vector3f::Zero());
  if (n == 0) return;
  // Each voxel's closed neighbourhood (itself included) in the order PCL's
  // octree lists a leaf's neighbours: voxel v's at [neighbour_begin[v] + v,
  // neighbour_begin[v + 1] + v + 1). Kept per calling thread; the workers
  // reach it through a reference (a thread_local named in a worker would be
  // the worker's own).
  thread_local std::vector<std::uint32_t> closed_storage;
  std::vector<std::uint32_t>& closed = closed_storage;
  closed.resize(voxels.neighbours.size() + n);
  const std::uint32_t* begin = voxels.neighbour_begin.data();
  const auto closed_begin = [begin](std::size_t v) { return begin[v] + static_cast<std::uint32_t>(v); };
  parallel_for(n, threads, [&] {
    return [&](std::size_t v) {
      // Keys differ by at most 1 per axis: a slot per offset, read in order.
      std::array<std::uint32_t, 27> slot;
      slot.fill(kNone);
      slot[static_cast<std::size_t>(pcl_rank(Eigen::Vector3i::Zero()))] = static_cast<std::uint32_t>(v);
      for (std::uint32_t e = begin[v]; e < begin[v + 1]; ++e) {
        const std::uint32_t u = voxels.neighbours[e];
        slot[static_cast<std::size_t>(pcl_rank(voxels.key[u] - voxels.key[v]))] = u;
      }
      std::uint32_t* out = closed.data() + closed_begin(v);
      for (const std::uint32_t u : slot) {
        if (u != kNone) *out++ = u;
      }
    };
  });
  // The positions, four floats each (the 4th 0), 16-byte aligned.
  thread_local std::vector<float, Eigen::aligned_allocator<float>> padded_storage;
  std::vector<float, Eigen::aligned_allocator<float>>& padded = padded_storage;
  padded.resize(4 * n);
  for (std::size_t v = 0; v < n; ++v) {
    padded[4 * v] = voxels.xyz[v].x(), padded[4 * v + 1] = voxels.xyz[v].y(), padded[4 * v + 2] = voxels.xyz[v].z();
    padded[4 * v + 3] = 0.0f;
  }
  parallel_for(n, threads, [&] {
    return [&](std::size_t v) {
      // computeVoxelData's list: v, then for each u of v's closed
      // neighbourhood, u and u's closed neighbourhood; K is v's position.
      const Eigen::Vector3f& k = voxels.xyz[v];
      const float* xyz = padded.data();
      const std::uint32_t* list = closed.data();
      Moments m(xyz + 4 * v);
      m.add(xyz + 4 * v);
      for (std::uint32_t e = closed_begin(v); e < closed_begin(v + 1); ++e) {
        const std::uint32_t u = list[e];
        m.add(xyz + 4 * u);
        const std::uint32_t last = closed_begin(u + 1);
        for (std::uint32_t f = closed_begin(u); f < last; ++f) m.add(xyz + 4 * list[f]);
      }
      // The rest of pcl::computePointNormal, as it is.
      Eigen::Matrix<float, 1, 9, Eigen::RowMajor> accu;
      float sums[9];
      m.sums(sums);
      accu << sums[0], sums[1], sums[2], sums[3], sums[4], sums[5], sums[6], sums[7], sums[8];
      accu /= static_cast<float>(m.count());
      Eigen::Vector4f centroid(accu[6] + k.x(), accu[7] + k.y(), accu[8] + k.z(), 1.0f);
      EIGEN_ALIGN16 Eigen::Matrix3f covariance;
      covariance.coeffRef(0) = accu[0] - accu[6] * accu[6];
      covariance.coeffRef(1) = accu[1] - accu[6] * accu[7];
      covariance.coeffRef(2) = accu[2] - accu[6] * accu[8];
      covariance.coeffRef(4) = accu[3] - accu[7] * accu[7];
      covariance.coeffRef(5) = accu[4] - accu[7] * accu[8];
      covariance.coeffRef(8) = accu[5] - accu[8] * accu[8];
      covariance.coeffRef(3) = covariance.coeff(1);
      covariance.coeffRef(6) = covariance.coeff(2);
      covariance.coeffRef(7) = covariance.coeff(5);
      Eigen::Vector4f normal;
      float curvature = 0.0f;
      pcl::solvePlaneParameters(covariance, centroid, normal, curvature);
      // computeVoxelData's last steps.
      pcl::flipNormalTowardsViewpoint(pcl::PointXYZ(k.x(), k.y(), k.z()), 0.0f, 0.0f, 0.0f, normal);
      normal[3] = 0.0f;
      normal.normalize();
      voxels.normal[v] = normal.head<3>();
    };
  });
}

}  // namespace affmap::engine::perception::internal
