#include "engine/perception/internal/vccs_flow.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/perception/internal/facing_camera.h"

namespace affmap::engine::perception::internal {
namespace {

/// A voxel's or a supervoxel's position, colour and normal.
struct Centre {
  Eigen::Vector3f xyz, rgb, normal;
};

/// Doubly linked member lists, one per supervoxel, through per-voxel links.
class Members {
 public:
  Members(std::size_t voxels, std::size_t supervoxels)
      : next_(voxels, -1), prev_(voxels, -1), head_(supervoxels, -1), size_(supervoxels, 0) {}
  void add(std::int32_t s, std::uint32_t v) {
    next_[v] = head_[s], prev_[v] = -1;
    if (head_[s] >= 0) prev_[head_[s]] = static_cast<std::int32_t>(v);
    head_[s] = static_cast<std::int32_t>(v);
    ++size_[s];
  }
  void remove(std::int32_t s, std::uint32_t v) {
    if (prev_[v] >= 0) next_[prev_[v]] = next_[v];
    else head_[s] = next_[v];
    if (next_[v] >= 0) prev_[next_[v]] = prev_[v];
    --size_[s];
  }
  std::int32_t head(std::int32_t s) const { return head_[s]; }
  std::int32_t next(std::uint32_t v) const { return next_[v]; }
  std::uint32_t size(std::int32_t s) const { return size_[s]; }

 private:
  std::vector<std::int32_t> next_, prev_, head_;
  std::vector<std::uint32_t> size_;
};

/// PCL's voxelDataDistance, its float operations in its order.
float vccs_distance(const Centre& c, const Centre& v, const SupervoxelOptions& o) {
  const float spatial = (c.xyz - v.xyz).norm() / o.seed_resolution;
  const float colour = (c.rgb - v.rgb).norm() / 255.0f;
  // Vector4f's dot product with 4th lanes 0: (x + z) + (y + 0).
  const float dot = (c.normal.x() * v.normal.x() + c.normal.z() * v.normal.z()) + (c.normal.y() * v.normal.y() + 0.0f);
  const float normal = 1.0f - std::fabs(dot);
  return normal * o.normal_importance + colour * o.colour_importance + spatial * o.spatial_importance;
}

/// PCL's updateCentroid for every supervoxel: the sums over the voxels it
/// holds (owned, and `held` ones it does not own) in ascending voxel order
/// (its leaf set's order; one pass over the voxels gives every supervoxel
/// its voxels in that order), the normal normalised as the 4-vector PCL
/// keeps it in.
void update_centres(const std::vector<Centre>& data, const std::vector<std::int32_t>& owner,
                    const std::vector<std::vector<std::uint32_t>>& held, std::size_t holding,
                    std::vector<Centre>& centre, std::vector<std::uint32_t>& count) {
  const std::size_t supervoxels = centre.size();
  count.assign(supervoxels, 0);
  thread_local std::vector<Centre> sum_storage;
  std::vector<Centre>& sum = sum_storage;
  sum.assign(supervoxels, Centre{Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()});
  const auto add = [&](std::size_t s, std::size_t v) {
    sum[s].xyz += data[v].xyz, sum[s].rgb += data[v].rgb, sum[s].normal += data[v].normal;
    ++count[s];
  };
  // Holders of a voxel by voxel, when any: (voxel, supervoxel) ascending.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> holders;
  if (holding > 0) {
    for (std::size_t s = 0; s < supervoxels; ++s) {
      for (const std::uint32_t v : held[s]) holders.emplace_back(v, static_cast<std::uint32_t>(s));
    }
    std::sort(holders.begin(), holders.end());
  }
  auto next = holders.begin();
  for (std::size_t v = 0; v < owner.size(); ++v) {
    if (owner[v] >= 0) add(static_cast<std::size_t>(owner[v]), v);
    for (; next != holders.end() && next->first == v; ++next) add(next->second, v);
  }
  for (std::size_t s = 0; s < supervoxels; ++s) {
    if (count[s] == 0) continue;
    const float n = static_cast<float>(count[s]);
    centre[s] = {sum[s].xyz / n, sum[s].rgb / n, normalised_as_pcl(sum[s].normal)};
  }
}

}  // namespace

Flow flow(const OrganisedVoxels& voxels, const std::vector<std::uint32_t>& seeds, const SupervoxelOptions& options) {
  const std::size_t n = voxels.size();
  std::vector<Centre> data(n);
  for (std::size_t v = 0; v < n; ++v) data[v] = {voxels.xyz[v], voxels.rgb[v], voxels.normal[v]};
  std::vector<std::int32_t> owner(n, -1);
  std::vector<float> claim(n, std::numeric_limits<float>::max());
  Members members(n, seeds.size());
  std::vector<Centre> centre(seeds.size());
  // held[s]: voxels s holds without owning them. As in PCL, where a voxel
  // seeding several supervoxels is in each one's leaf set but owned by the
  // last; the others keep holding it (they expand from it and count it in
  // their centroid) until they take it back, which only a smaller distance
  // than its claim does. Nearly always empty.
  std::vector<std::vector<std::uint32_t>> held(seeds.size());
  std::size_t holding = 0;
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    const std::uint32_t v = seeds[s];
    if (owner[v] >= 0) {
      members.remove(owner[v], v);
      held[static_cast<std::size_t>(owner[v])].push_back(v);
      ++holding;
    }
    owner[v] = static_cast<std::int32_t>(s);
    members.add(static_cast<std::int32_t>(s), v);
    // As PCL: the first iteration measures from an all-zero centroid, and a
    // seed keeps the "unclaimed" distance.
    centre[s] = {Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()};
  }
  const int depth = static_cast<int>(1.8f * options.seed_resolution / options.voxel_resolution);
  // A voxel is looked at once per turn: from one centroid, a second look
  // gives the same distance and the same decision.
  std::vector<std::uint32_t> seen(n, 0), candidates;
  std::vector<float> distance;
  std::vector<std::uint32_t> count;
  std::uint32_t turn = 0;
  for (int iteration = 1; iteration < depth; ++iteration) {
    for (std::size_t si = 0; si < seeds.size(); ++si) {
      const auto s = static_cast<std::int32_t>(si);
      if (members.size(s) == 0 && held[si].empty()) continue;
      ++turn;
      std::size_t found = 0;
      // A held voxel is its own neighbour in PCL's octree, and not s's.
      for (const std::uint32_t v : held[si]) {
        if (candidates.size() < found + 1) candidates.resize(2 * (found + 1));
        if (seen[v] != turn) seen[v] = turn, candidates[found++] = v;
      }
      const auto expand_from = [&](std::uint32_t v) {
        const std::uint32_t first = voxels.neighbour_begin[v], last = voxels.neighbour_begin[v + 1];
        if (candidates.size() < found + (last - first)) candidates.resize(2 * (found + (last - first)));
        // Branch-free: whether a neighbour is s's own is a coin toss.
        for (std::uint32_t e = first; e < last; ++e) {
          const std::uint32_t u = voxels.neighbours[e];
          const bool fresh = (owner[u] != s) & (seen[u] != turn);
          seen[u] = turn;
          candidates[found] = u;
          found += fresh;
        }
      };
      for (const std::uint32_t v : held[si]) expand_from(v);
      for (std::int32_t v = members.head(s); v >= 0; v = members.next(static_cast<std::uint32_t>(v))) {
        expand_from(static_cast<std::uint32_t>(v));
      }
      const Centre& c = centre[si];
      distance.resize(found);
      for (std::size_t k = 0; k < found; ++k) distance[k] = vccs_distance(c, data[candidates[k]], options);
      for (std::size_t k = 0; k < found; ++k) {
        const std::uint32_t u = candidates[k];
        if (!(distance[k] < claim[u])) continue;
        claim[u] = distance[k];
        if (owner[u] >= 0) members.remove(owner[u], u);
        owner[u] = s;
        members.add(s, u);
        if (holding > 0) {
          auto& mine = held[si];
          const auto it = std::find(mine.begin(), mine.end(), u);
          if (it != mine.end()) mine.erase(it), --holding;
        }
      }
    }
    update_centres(data, owner, held, holding, centre, count);
  }
  return {std::move(owner), std::move(held)};
}

}  // namespace affmap::engine::perception::internal
