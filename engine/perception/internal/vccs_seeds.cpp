#include "engine/perception/internal/vccs_seeds.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "engine/perception/internal/radix_sort.h"
#include "engine/perception/internal/voxel_hash.h"

namespace affmap::engine::perception::internal {
namespace {

std::uint64_t pack(const Eigen::Vector3i& k) {
  return static_cast<std::uint64_t>(k.x()) | static_cast<std::uint64_t>(k.y()) << 21 |
         static_cast<std::uint64_t>(k.z()) << 42;
}

/// The minimum corner of PCL's seed octree after every voxel position was
/// added in voxel order (OctreePointCloud::adoptBoundingBoxToPoint, in double as
/// there): a box of one cell around the first position, centred in a cube of
/// two, then doubled — away from each axis's upper bound unless the point
/// lies beyond it — until each point falls inside.
Eigen::Vector3d seed_lattice(const OrganisedVoxels& voxels, double res) {
  const double eps = std::numeric_limits<float>::epsilon();
  const Eigen::Vector3f& first = voxels.xyz[0];
  Eigen::Vector3d lo, hi;
  for (int a = 0; a < 3; ++a) lo[a] = first[a] - res / 2, hi[a] = first[a] + res / 2;
  // getKeyBitSize on that box: depth 1, and the box centred in it.
  int depth = 1;
  for (int a = 0; a < 3; ++a) {
    const double over = (static_cast<double>(1 << depth) * res - (hi[a] - lo[a])) / 2.0;
    if (over > eps) lo[a] -= over, hi[a] += over;
  }
  for (const Eigen::Vector3f& p : voxels.xyz) {
    while (true) {
      bool outside = false;
      std::array<bool, 3> above{};
      for (int a = 0; a < 3; ++a) {
        above[a] = p[a] >= hi[a];
        outside = outside || p[a] < lo[a] || above[a];
      }
      if (!outside) break;
      const double side = static_cast<double>(1 << depth) * res;
      for (int a = 0; a < 3; ++a) {
        if (!above[a]) lo[a] -= side;
      }
      ++depth;
      for (int a = 0; a < 3; ++a) hi[a] = lo[a] + (static_cast<double>(1 << depth) * res - eps);
    }
  }
  return lo;
}

/// Occupied seed cells: keys, member voxels (CSR), and a hash from key to cell.
struct Cells {
  std::vector<Eigen::Vector3i> key;
  std::vector<std::uint32_t> begin, members;
  VoxelHash index;

  std::int64_t find(const Eigen::Vector3i& k) const { return k.minCoeff() < 0 ? -1 : index.find(pack(k)); }

  /// Calls visit(voxel) for the members of the 27 cells around `k`, cell by
  /// cell (dx, then dy, then dz) in voxel order; stops and returns true as
  /// soon as visit does.
  template <class Visit>
  bool around(const Eigen::Vector3i& k, Visit&& visit) const {
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const std::int64_t c = find(k + Eigen::Vector3i(dx, dy, dz));
          if (c < 0) continue;
          for (std::uint32_t m = begin[c]; m < begin[c + 1]; ++m) {
            if (visit(members[m])) return true;
          }
        }
      }
    }
    return false;
  }
};

/// Cells of the lattice, members listed in voxel order.
Cells seed_cells(const OrganisedVoxels& voxels, const Eigen::Vector3d& lo, double res) {
  Cells cells;
  cells.index.reset(voxels.size() / 8);
  std::vector<std::uint32_t> cell_of(voxels.size());
  for (std::uint32_t v = 0; v < voxels.size(); ++v) {
    Eigen::Vector3i k;
    // OctreePointCloud::genOctreeKeyforPoint.
    for (int a = 0; a < 3; ++a) k[a] = static_cast<int>((voxels.xyz[v][a] - lo[a]) / res);
    bool inserted = false;
    cell_of[v] = cells.index.find_or_insert(pack(k), static_cast<std::uint32_t>(cells.key.size()), inserted);
    if (inserted) cells.key.push_back(k);
  }
  cells.begin.assign(cells.key.size() + 1, 0);
  for (std::uint32_t c : cell_of) ++cells.begin[c + 1];
  for (std::size_t c = 0; c < cells.key.size(); ++c) cells.begin[c + 1] += cells.begin[c];
  cells.members.resize(voxels.size());
  std::vector<std::uint32_t> fill(cells.begin.begin(), cells.begin.end() - 1);
  for (std::uint32_t v = 0; v < voxels.size(); ++v) cells.members[fill[cell_of[v]]++] = v;
  return cells;
}

/// FLANN's squared L2 distance in float.
float distance2(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const float dx = a.x() - b.x(), dy = a.y() - b.y(), dz = a.z() - b.z();
  return dx * dx + dy * dy + dz * dz;
}

/// The voxel nearest `centre` among those of the 27 cells around `key`
/// (which hold it: the cell's own voxels are within half a diagonal); the
/// first in voxel order on a tie.
std::uint32_t nearest(const OrganisedVoxels& voxels, const Cells& cells, const Eigen::Vector3i& key,
                      const Eigen::Vector3f& centre) {
  float best = std::numeric_limits<float>::infinity();
  std::uint32_t found = 0;
  cells.around(key, [&](std::uint32_t v) {
    const float d = distance2(voxels.xyz[v], centre);
    if (d < best || (d == best && v < found)) best = d, found = v;
    return false;
  });
  return found;
}

/// Whether more than `min_count` voxels lie closer than `radius` to voxel s
/// (itself included), counting in the 27 cells around s's (radius ≤ a cell).
bool dense_enough(const OrganisedVoxels& voxels, const Cells& cells, const Eigen::Vector3d& lo, double res,
                  std::uint32_t s, float radius, float min_count) {
  Eigen::Vector3i key;
  for (int a = 0; a < 3; ++a) key[a] = static_cast<int>((voxels.xyz[s][a] - lo[a]) / res);
  const float r2 = radius * radius;
  int count = 0;
  return cells.around(key, [&](std::uint32_t v) {
    count += distance2(voxels.xyz[v], voxels.xyz[s]) < r2;
    return static_cast<float>(count) > min_count;
  });
}

}  // namespace

std::vector<std::uint32_t> select_seeds(const OrganisedVoxels& voxels, float voxel_resolution,
                                        float seed_resolution) {
  if (voxels.size() == 0) return {};
  const double res = seed_resolution;
  const Eigen::Vector3d lo = seed_lattice(voxels, res);
  const Cells cells = seed_cells(voxels, lo, res);
  // The seed octree's leaves in depth-first order.
  std::vector<KeyedIndex> leaves(cells.key.size()), scratch;
  for (std::size_t c = 0; c < cells.key.size(); ++c) {
    const Eigen::Vector3i& k = cells.key[c];
    leaves[c] = {morton(static_cast<std::uint32_t>(k.x()), static_cast<std::uint32_t>(k.y()),
                        static_cast<std::uint32_t>(k.z())),
                 static_cast<std::uint32_t>(c)};
  }
  radix_sort(leaves, 63, scratch);
  // As PCL computes them, in float.
  const float radius = 0.5f * seed_resolution;
  const float min_count = 0.05f * radius * radius * 3.1415926536f / (voxel_resolution * voxel_resolution);
  std::vector<std::uint32_t> seeds;
  for (const KeyedIndex& leaf : leaves) {
    const Eigen::Vector3i& k = cells.key[leaf.second];
    Eigen::Vector3f centre;
    for (int a = 0; a < 3; ++a) centre[a] = static_cast<float>((static_cast<double>(k[a]) + 0.5f) * res + lo[a]);
    const std::uint32_t s = nearest(voxels, cells, k, centre);
    if (dense_enough(voxels, cells, lo, res, s, radius, min_count)) seeds.push_back(s);
  }
  return seeds;
}

}  // namespace affmap::engine::perception::internal
