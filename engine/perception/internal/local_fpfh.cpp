#include "engine/perception/internal/local_fpfh.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <pcl/features/fpfh.h>
#include "engine/perception/internal/pair_bins.h"
#include "engine/perception/internal/parallel.h"

namespace affmap::engine::perception::internal {
namespace {

using Estimator = pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33>;
constexpr int kBins = 11;
constexpr int kSpfh = 3 * kBins;

/// Voxels of segment i and of its adjacent segments.
pcl::Indices local_voxels(const core::Segmentation& s, std::size_t i) {
  pcl::Indices out;
  auto add = [&](std::uint32_t id) {
    for (std::uint32_t v : s.segments[id].voxel_indices) out.push_back(static_cast<pcl::index_t>(v));
  };
  add(static_cast<std::uint32_t>(i));
  for (std::uint32_t j : s.adjacency[i]) add(j);
  return out;
}

/// SPFH pair counts: per voxel, 33 bin counts and the neighbour count. Integer
/// counts make the sum over threads exact and order-independent.
struct Counts {
  std::vector<std::uint32_t> bins;       // voxel-major, kSpfh per voxel
  std::vector<std::uint32_t> neighbours;
  explicit Counts(std::size_t voxels) : bins(voxels * kSpfh, 0), neighbours(voxels, 0) {}
  void add(const Counts& o) {
    for (std::size_t k = 0; k < bins.size(); ++k) bins[k] += o.bins[k];
    for (std::size_t k = 0; k < neighbours.size(); ++k) neighbours[k] += o.neighbours[k];
  }
};

/// Counts every unordered voxel pair (v, u), v in segment i, u in its local
/// set with u > v, within the radius, for both ends. PCL's pair features are
/// symmetric (computePairFeatures orders the pair by its normals' angles), so
/// one evaluation serves the SPFH of v and of u; and u is in v's local set
/// exactly when v is in u's, adjacency being symmetric. The bins are PCL's
/// (see pair_bins.h).
void count_segment(const core::Segmentation& s, std::size_t i, float radius, Counts& c,
                   PairCandidates& candidates, std::vector<std::uint32_t>& ends,
                   std::vector<PairBin>& bins) {
  // Ascending, so that the u > v of each v are a suffix (counts are integers:
  // the order does not matter).
  pcl::Indices local = local_voxels(s, i);
  std::sort(local.begin(), local.end());
  const float r2 = radius * radius;
  candidates.clear();
  candidates.reserve_more(local.size());
  for (std::uint32_t v : s.segments[i].voxel_indices) {
    const core::Point& pv = s.voxels.points[v];
    candidates.clear();
    ends.clear();
    const auto first = std::upper_bound(local.begin(), local.end(), static_cast<pcl::index_t>(v));
    for (auto it = first; it != local.end(); ++it) {
      const auto u = static_cast<std::uint32_t>(*it);
      const core::Point& pu = s.voxels.points[u];
      const float dx = pu.x - pv.x, dy = pu.y - pv.y, dz = pu.z - pv.z;
      // Eigen's Vector4f squaredNorm, lane order included.
      if ((dx * dx + dz * dz) + (dy * dy + 0.0f) > r2) continue;
      candidates.push(pu.x, pu.y, pu.z, s.voxel_normals[u]);
      ends.push_back(u);
    }
    pair_bins(Eigen::Vector3f(pv.x, pv.y, pv.z), s.voxel_normals[v], candidates, bins);
    for (std::size_t k = 0; k < ends.size(); ++k) {
      const std::uint32_t u = ends[k];
      ++c.neighbours[v];
      ++c.neighbours[u];
      if (!bins[k].valid) continue;
      for (std::uint32_t w : {v, u}) {
        std::uint32_t* row = &c.bins[static_cast<std::size_t>(w) * kSpfh];
        ++row[bins[k].theta], ++row[kBins + bins[k].alpha], ++row[2 * kBins + bins[k].phi];
      }
    }
  }
}

/// The members of `candidates` within `radius` of `at`, with squared distances.
void within(const core::Segmentation& s, const pcl::Indices& candidates, const Eigen::Vector3f& at,
            float radius, pcl::Indices& found, std::vector<float>& d2) {
  found.clear();
  d2.clear();
  for (pcl::index_t u : candidates) {
    const core::Point& p = s.voxels.points[static_cast<std::size_t>(u)];
    const float d = (Eigen::Vector3f(p.x, p.y, p.z) - at).squaredNorm();
    if (d <= radius * radius) {
      found.push_back(u);
      d2.push_back(d);
    }
  }
}

}  // namespace

Eigen::MatrixXf local_fpfh(const core::Segmentation& segmentation, float radius, int threads) {
  const std::size_t n = segmentation.segments.size();
  const std::size_t v_count = segmentation.voxels.size();
  // Pass 1: SPFH pair counts, one Counts per worker, summed exactly.
  std::vector<std::unique_ptr<Counts>> partial;
  parallel_for(n, threads, [&] {
    partial.push_back(std::make_unique<Counts>(v_count));
    Counts* mine = partial.back().get();
    return [&, mine, candidates = PairCandidates(), ends = std::vector<std::uint32_t>(),
            bins = std::vector<PairBin>()](std::size_t i) mutable {
      count_segment(segmentation, i, radius, *mine, candidates, ends, bins);
    };
  });
  Counts& total = *partial.front();
  for (std::size_t t = 1; t < partial.size(); ++t) total.add(*partial[t]);
  // PCL's SPFH scale: each pair adds 100 / (neighbours) to its bins.
  Eigen::MatrixXf f1 = Eigen::MatrixXf::Zero(static_cast<Eigen::Index>(v_count), kBins);
  Eigen::MatrixXf f2 = f1, f3 = f1;
  for (std::size_t v = 0; v < v_count; ++v) {
    if (total.neighbours[v] == 0) continue;
    const float incr = 100.0f / static_cast<float>(total.neighbours[v]);
    const std::uint32_t* row = &total.bins[v * kSpfh];
    for (int k = 0; k < kBins; ++k) {
      f1(static_cast<Eigen::Index>(v), k) = incr * static_cast<float>(row[k]);
      f2(static_cast<Eigen::Index>(v), k) = incr * static_cast<float>(row[kBins + k]);
      f3(static_cast<Eigen::Index>(v), k) = incr * static_cast<float>(row[2 * kBins + k]);
    }
  }
  // Pass 2: PCL's 1/d² weighting of the SPFHs around each centroid.
  Eigen::MatrixXf out = Eigen::MatrixXf::Zero(kSpfh, static_cast<Eigen::Index>(n));
  parallel_for(n, threads, [&] {
    return [&, estimator = Estimator(), found = pcl::Indices(), d2 = std::vector<float>(),
            h = Eigen::VectorXf()](std::size_t i) mutable {
      within(segmentation, local_voxels(segmentation, i), segmentation.segments[i].centroid, radius,
             found, d2);
      if (found.empty()) return;
      estimator.weightPointSPFHSignature(f1, f2, f3, found, d2, h);
      for (int k = 0; k < kSpfh; ++k) {
        out(k, static_cast<Eigen::Index>(i)) = std::isfinite(h[k]) ? std::min(h[k] / 100.0f, 1.0f) : 0.0f;
      }
    };
  });
  return out;
}

}  // namespace affmap::engine::perception::internal
