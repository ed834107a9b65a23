#include "engine/perception/internal/organised_voxels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "engine/perception/internal/radix_sort.h"
#include "engine/perception/internal/voxel_hash.h"

namespace affmap::engine::perception::internal {
namespace {

/// Grids up to 2^20 voxels a side.
constexpr int kMaxDepth = 20;

/// PCL's voxel grid: origin, resolution, and the packing of keys.
struct Grid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double resolution = 1, inverse = 1;
  /// Bits per packed field: a side of 2^depth voxels needs depth; one more
  /// keeps x ± 1 from reaching the y field (see sweep_neighbours).
  int bits = 1;

  std::uint64_t pack(const Eigen::Vector3i& k) const {
    return static_cast<std::uint64_t>(k.x()) | static_cast<std::uint64_t>(k.y()) << bits |
           static_cast<std::uint64_t>(k.z()) << 2 * bits;
  }
  /// ⌊(q − origin) / resolution⌋ computed as PCL does (a division in
  /// double), by a product where the two cannot differ: they are within a few
  /// ulps (< 1e-9 at 2^20), so only a quotient within 1e-6 of an integer is
  /// divided again.
  int key(double q, int axis) const {
    const double d = q - origin[axis];  // ≥ 0: the origin is below every point
    const double t = d * inverse;
    const int k = static_cast<int>(t);
    // |frac − ½| < ½ − 10⁻⁶: one test, almost always true.
    if (std::fabs(t - k - 0.5) < 0.5 - 1e-6) return k;
    return static_cast<int>(d / resolution);
  }
};

/// The coordinates a point is keyed by: PCL's transformFunction when asked.
Eigen::Vector3f keyed(const core::Point& p, bool camera_transform) {
  if (!camera_transform) return {p.x, p.y, p.z};
  return {p.x / p.z, p.y / p.z, std::log(p.z)};
}

/// PCL's grid origin (OctreePointCloud::getKeyBitSize): the points' minimum
/// moved so that they sit in the middle of a cube of 2^depth voxels.
/// @return false when that cube is over 2^20 voxels a side
bool grid_of(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, double res, Grid& grid) {
  const double eps = std::numeric_limits<float>::epsilon();
  std::uint32_t max_voxels = 2;
  for (int a = 0; a < 3; ++a) {
    const double keys = std::ceil((static_cast<double>(hi[a]) - lo[a] - eps) / res);
    if (!(keys < double(1u << 30))) return false;
    max_voxels = std::max(max_voxels, static_cast<std::uint32_t>(std::max(keys, 0.0)));
  }
  const int depth = static_cast<int>(std::ceil(std::log2(static_cast<double>(max_voxels)) - eps));
  if (depth > kMaxDepth) return false;
  const double side = static_cast<double>(1u << depth) * res;
  for (int a = 0; a < 3; ++a) {
    const double over = (side - (static_cast<double>(hi[a]) - lo[a])) / 2.0;
    grid.origin[a] = over > eps ? lo[a] - over : lo[a];
  }
  grid.resolution = res;
  grid.inverse = 1.0 / res;
  grid.bits = depth + 1;
  return true;
}

/// Positions 0..n−1 of `keys` sorted ascending (stable).
void sorted_order(const std::vector<std::uint64_t>& keys, int key_bits, std::vector<std::uint32_t>& order) {
  thread_local std::vector<KeyedIndex> items, scratch;
  items.resize(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) items[i] = {keys[i], static_cast<std::uint32_t>(i)};
  radix_sort(items, key_bits, scratch);
  order.resize(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) order[i] = items[i].second;
}

/// Every pair of keys at most 1 apart on each axis, by one sweep over the
/// keys sorted ascending (z, then y, then x): for each of the 9 (dz, dy) the
/// keys (x − 1 .. x + 1, y + dy, z + dz) are one contiguous run of packed
/// keys, which moves forward with the voxel, so 9 cursors find them all.
/// Fields hold values below 2^(bits − 1), so a packed key ± 1 never aliases a
/// voxel of another row. Output in sorted positions, CSR, by offset (dz, dy,
/// dx).
void sweep_neighbours(const Grid& grid, const std::vector<std::int64_t>& key, std::vector<std::uint32_t>& begin,
                      std::vector<std::uint32_t>& out) {
  const std::size_t n = key.size();
  std::array<std::int64_t, 9> offset{};
  for (int dz = -1, j = 0; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      offset[j++] = dz * (std::int64_t{1} << 2 * grid.bits) + dy * (std::int64_t{1} << grid.bits);
    }
  }
  std::array<std::size_t, 9> cursor{};
  begin.assign(n + 1, 0);
  out.clear();
  out.reserve(14 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < offset.size(); ++j) {
      const std::int64_t lo = key[i] + offset[j] - 1, hi = lo + 2;
      std::size_t& c = cursor[j];
      while (c < n && key[c] < lo) ++c;
      for (std::size_t q = c; q < n && key[q] <= hi; ++q) {
        if (q != i) out.push_back(static_cast<std::uint32_t>(q));
      }
    }
    begin[i + 1] = static_cast<std::uint32_t>(out.size());
  }
}

/// Finds the neighbours and renumbers the voxels (first-seen order) in PCL's
/// order: ascending Morton code of their keys.
void renumber(const Grid& grid, OrganisedVoxels& v) {
  const std::size_t n = v.size();
  thread_local std::vector<std::uint64_t> code;
  thread_local std::vector<std::int64_t> sorted_key;
  thread_local std::vector<std::uint32_t> by_key, by_morton, rank, sweep_begin, sweep;
  code.resize(n);
  for (std::size_t i = 0; i < n; ++i) code[i] = grid.pack(v.key[i]);
  sorted_order(code, 3 * grid.bits, by_key);
  sorted_key.resize(n);
  for (std::size_t j = 0; j < n; ++j) sorted_key[j] = static_cast<std::int64_t>(code[by_key[j]]);
  sweep_neighbours(grid, sorted_key, sweep_begin, sweep);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i& k = v.key[i];
    code[i] = morton(static_cast<std::uint32_t>(k.x()), static_cast<std::uint32_t>(k.y()), static_cast<std::uint32_t>(k.z()));
  }
  sorted_order(code, 3 * (grid.bits - 1), by_morton);
  rank.resize(n);
  for (std::size_t r = 0; r < n; ++r) rank[by_morton[r]] = static_cast<std::uint32_t>(r);
  // Sweep positions → voxel ids, then neighbour lists in the new numbering.
  std::vector<std::uint32_t> position(n);
  for (std::size_t j = 0; j < n; ++j) position[rank[by_key[j]]] = static_cast<std::uint32_t>(j);
  v.neighbour_begin.assign(n + 1, 0);
  v.neighbours.resize(sweep.size());
  for (std::size_t r = 0, e = 0; r < n; ++r) {
    const std::uint32_t j = position[r];
    for (std::uint32_t k = sweep_begin[j]; k < sweep_begin[j + 1]; ++k) v.neighbours[e++] = rank[by_key[sweep[k]]];
    v.neighbour_begin[r + 1] = static_cast<std::uint32_t>(e);
  }
  thread_local OrganisedVoxels renumbered;
  renumbered.key.resize(n), renumbered.xyz.resize(n), renumbered.rgb.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    renumbered.key[rank[i]] = v.key[i], renumbered.xyz[rank[i]] = v.xyz[i], renumbered.rgb[rank[i]] = v.rgb[i];
  }
  v.key.swap(renumbered.key), v.xyz.swap(renumbered.xyz), v.rgb.swap(renumbered.rgb);
  for (std::int32_t& i : v.voxel_of_point) {
    if (i >= 0) i = static_cast<std::int32_t>(rank[i]);
  }
}

/// The points voxelised (valid, and finite once keyed), with their keyed
/// coordinates' bounds.
void keyed_points(const core::Cloud& cloud, bool camera_transform, std::vector<std::uint32_t>& points,
                  Eigen::Vector3f& lo, Eigen::Vector3f& hi) {
  const float inf = std::numeric_limits<float>::infinity();
  lo = Eigen::Vector3f::Constant(inf), hi = Eigen::Vector3f::Constant(-inf);
  points.clear();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const core::Point& p = cloud.points[i];
    if (!p.valid()) continue;
    const Eigen::Vector3f q = keyed(p, camera_transform);
    if (camera_transform && !q.allFinite()) continue;
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    points.push_back(static_cast<std::uint32_t>(i));
  }
}

/// Sums each point into its voxel (voxels numbered as first seen). A run of
/// points in one voxel (a grid row mostly repeats the previous voxel) sums in
/// registers, starting from and returning to the voxel's stored sums, so each
/// voxel's sums take its points' values in point order, as PCL adds them.
void accumulate(const core::Cloud& cloud, const std::vector<std::uint32_t>& points, const Grid& grid,
                bool camera_transform, OrganisedVoxels& out) {
  thread_local VoxelHash hash;
  thread_local std::vector<std::uint32_t> count;
  hash.reset(points.size() / 8);
  count.clear();
  std::uint64_t last = VoxelHash::kEmpty;
  std::uint32_t voxel = 0, n = 0;
  Eigen::Vector3f xyz = Eigen::Vector3f::Zero(), rgb = Eigen::Vector3f::Zero();
  std::int32_t* voxel_of_point = out.voxel_of_point.data();
  for (std::uint32_t i : points) {
    const core::Point& p = cloud.points[i];
    const Eigen::Vector3f q = keyed(p, camera_transform);
    const Eigen::Vector3i k(grid.key(q.x(), 0), grid.key(q.y(), 1), grid.key(q.z(), 2));
    const std::uint64_t packed = grid.pack(k);
    if (packed != last) {
      if (last != VoxelHash::kEmpty) out.xyz[voxel] = xyz, out.rgb[voxel] = rgb, count[voxel] = n;
      bool inserted = false;
      voxel = hash.find_or_insert(packed, static_cast<std::uint32_t>(out.key.size()), inserted);
      last = packed;
      if (inserted) {
        out.key.push_back(k);
        out.xyz.emplace_back(Eigen::Vector3f::Zero());
        out.rgb.emplace_back(Eigen::Vector3f::Zero());
        count.push_back(0);
      }
      xyz = out.xyz[voxel], rgb = out.rgb[voxel], n = count[voxel];
      voxel_of_point = out.voxel_of_point.data();
    }
    voxel_of_point[i] = static_cast<std::int32_t>(voxel);
    xyz += Eigen::Vector3f(p.x, p.y, p.z);
    rgb += Eigen::Vector3f(p.r, p.g, p.b);
    ++n;
  }
  if (last != VoxelHash::kEmpty) out.xyz[voxel] = xyz, out.rgb[voxel] = rgb, count[voxel] = n;
  for (std::size_t v = 0; v < out.size(); ++v) {
    out.xyz[v] /= static_cast<float>(count[v]);
    out.rgb[v] /= static_cast<float>(count[v]);
  }
}

}  // namespace

bool voxelise(const core::Cloud& cloud, float resolution, bool camera_transform, OrganisedVoxels& out) {
  thread_local std::vector<std::uint32_t> points;
  Eigen::Vector3f lo, hi;
  keyed_points(cloud, camera_transform, points, lo, hi);
  Grid grid;
  if (lo.x() <= hi.x() && !grid_of(lo, hi, resolution, grid)) return false;
  // Cleared, not freed: a frame loop reuses the storage.
  out.key.clear(), out.xyz.clear(), out.rgb.clear(), out.normal.clear();
  out.neighbour_begin.assign(1, 0);
  out.neighbours.clear();
  out.voxel_of_point.assign(cloud.size(), -1);
  if (lo.x() > hi.x()) return true;
  accumulate(cloud, points, grid, camera_transform, out);
  renumber(grid, out);
  return true;
}

}  // namespace affmap::engine::perception::internal
