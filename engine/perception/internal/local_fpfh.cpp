#include "engine/perception/internal/local_fpfh.h"

#include <algorithm>
#include <cmath>
#include <memory>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <pcl/types.h>

#include "engine/perception/internal/pair_bins.h"
#include "engine/perception/internal/parallel.h"

namespace affmap::engine::perception::internal {
namespace {

constexpr int kBins = 11;
constexpr int kSpfh = 3 * kBins;

/// Voxels of segment i and of its adjacent segments, ascending: the
/// segments' lists concatenated in the order of their first voxel, which is
/// already ascending when each segment's voxels are one range (segment()'s
/// layout); sorted otherwise.
void local_voxels(const core::Segmentation& s, std::size_t i, std::vector<std::uint32_t>& segments,
                  pcl::Indices& out) {
  segments.assign(1, static_cast<std::uint32_t>(i));
  segments.insert(segments.end(), s.adjacency[i].begin(), s.adjacency[i].end());
  auto first = [&](std::uint32_t id) {
    const auto& v = s.segments[id].voxel_indices;
    return v.empty() ? 0u : v.front();
  };
  std::sort(segments.begin(), segments.end(), [&](std::uint32_t a, std::uint32_t b) { return first(a) < first(b); });
  out.clear();
  for (std::uint32_t id : segments) {
    for (std::uint32_t v : s.segments[id].voxel_indices) out.push_back(static_cast<pcl::index_t>(v));
  }
  if (!std::is_sorted(out.begin(), out.end())) std::sort(out.begin(), out.end());
}

/// Voxels of segment i, then of each adjacent segment in adjacency order:
/// the order the centroid's neighbours are weighted in.
void neighbourhood(const core::Segmentation& s, std::size_t i, pcl::Indices& out) {
  out.clear();
  auto add = [&](std::uint32_t id) {
    for (std::uint32_t v : s.segments[id].voxel_indices) out.push_back(static_cast<pcl::index_t>(v));
  };
  add(static_cast<std::uint32_t>(i));
  for (std::uint32_t j : s.adjacency[i]) add(j);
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

/// The voxels of a segment's neighbourhood (local_voxels, ascending) as
/// structure of arrays, gathered once per segment.
struct LocalSet {
  std::vector<std::uint32_t> segments;
  pcl::Indices local;
  std::vector<std::uint32_t> index, passing;
  std::vector<float> x, y, z, nx, ny, nz;

  void gather(const core::Segmentation& s, const pcl::Indices& voxels) {
    const std::size_t n = voxels.size();
    index.resize(n), passing.resize(n + 4);
    for (auto* a : {&x, &y, &z, &nx, &ny, &nz}) a->resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const auto v = static_cast<std::uint32_t>(voxels[k]);
      const core::Point& p = s.voxels.points[v];
      const Eigen::Vector3f& normal = s.voxel_normals[v];
      index[k] = v, x[k] = p.x, y[k] = p.y, z[k] = p.z;
      nx[k] = normal.x(), ny[k] = normal.y(), nz[k] = normal.z();
    }
  }
};

/// Positions k in [first, size) of the set within the radius of p, into
/// set.passing; returns how many. The distance is Eigen's Vector4f
/// squaredNorm, lane order included: (dx² + dz²) + (dy² + 0).
std::size_t within_radius(LocalSet& set, std::size_t first, float px, float py, float pz, float r2) {
  const std::size_t n = set.x.size();
  std::uint32_t* passing = set.passing.data();
  std::size_t m = 0, k = first;
#if defined(__SSE2__)
  // Four at a time; about a third pass, in no predictable pattern, so the
  // passing lanes are read off a bit mask instead of tested one by one.
  const __m128 vx = _mm_set1_ps(px), vy = _mm_set1_ps(py), vz = _mm_set1_ps(pz), vr = _mm_set1_ps(r2);
  const __m128 zero = _mm_setzero_ps();
  for (; k + 4 <= n; k += 4) {
    const __m128 dx = _mm_sub_ps(_mm_loadu_ps(&set.x[k]), vx);
    const __m128 dy = _mm_sub_ps(_mm_loadu_ps(&set.y[k]), vy);
    const __m128 dz = _mm_sub_ps(_mm_loadu_ps(&set.z[k]), vz);
    const __m128 d2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dz, dz)),
                                 _mm_add_ps(_mm_mul_ps(dy, dy), zero));
    for (int mask = _mm_movemask_ps(_mm_cmple_ps(d2, vr)); mask != 0; mask &= mask - 1) {
      passing[m++] = static_cast<std::uint32_t>(k) + static_cast<std::uint32_t>(__builtin_ctz(mask));
    }
  }
#endif
  for (; k < n; ++k) {
    const float dx = set.x[k] - px, dy = set.y[k] - py, dz = set.z[k] - pz;
    passing[m] = static_cast<std::uint32_t>(k);
    m += (dx * dx + dz * dz) + (dy * dy + 0.0f) <= r2;
  }
  return m;
}

/// The first m passing members of the set, into candidates.
void gather(const LocalSet& set, std::size_t m, PairCandidates& c) {
  c.resize(m);
  const std::uint32_t* __restrict at = set.passing.data();
  const std::vector<float>* from[6] = {&set.x, &set.y, &set.z, &set.nx, &set.ny, &set.nz};
  std::vector<float>* to[6] = {&c.x, &c.y, &c.z, &c.nx, &c.ny, &c.nz};
  for (int a = 0; a < 6; ++a) {
    const float* __restrict src = from[a]->data();
    float* __restrict dst = to[a]->data();
    for (std::size_t k = 0; k < m; ++k) dst[k] = src[at[k]];
  }
}

/// Counts every unordered voxel pair (v, u), v in segment i, u in its local
/// set with u > v, within the radius, for both ends. PCL's pair features are
/// symmetric (computePairFeatures orders the pair by its normals' angles), so
/// one evaluation serves the SPFH of v and of u; and u is in v's local set
/// exactly when v is in u's, adjacency being symmetric. The bins are PCL's
/// (see pair_bins.h).
void count_segment(const core::Segmentation& s, std::size_t i, float radius, Counts& c, LocalSet& set,
                   PairCandidates& candidates, std::vector<PairBin>& bins) {
  // Ascending, so that the u > v of each v are a suffix (counts are integers:
  // the order does not matter).
  local_voxels(s, i, set.segments, set.local);
  const pcl::Indices& local = set.local;
  set.gather(s, local);
  const float r2 = radius * radius;
  candidates.clear();
  candidates.reserve_more(local.size());
  for (std::uint32_t v : s.segments[i].voxel_indices) {
    const core::Point& pv = s.voxels.points[v];
    const std::size_t first = static_cast<std::size_t>(
        std::upper_bound(set.index.begin(), set.index.end(), v) - set.index.begin());
    const std::size_t m = within_radius(set, first, pv.x, pv.y, pv.z, r2);
    gather(set, m, candidates);
    pair_bins(Eigen::Vector3f(pv.x, pv.y, pv.z), s.voxel_normals[v], candidates, bins);
    c.neighbours[v] += static_cast<std::uint32_t>(m);
    std::uint32_t* row_v = &c.bins[static_cast<std::size_t>(v) * kSpfh];
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t u = set.index[set.passing[k]];
      ++c.neighbours[u];
      if (!bins[k].valid) continue;
      std::uint32_t* row_u = &c.bins[static_cast<std::size_t>(u) * kSpfh];
      ++row_v[bins[k].theta], ++row_v[kBins + bins[k].alpha], ++row_v[2 * kBins + bins[k].phi];
      ++row_u[bins[k].theta], ++row_u[kBins + bins[k].alpha], ++row_u[2 * kBins + bins[k].phi];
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

/// FPFHEstimation::weightPointSPFHSignature with the SPFHs stored 33 to a
/// voxel: the same float and double operations in the same order, so the
/// same values. The SPFH of each found voxel (but one at distance 0) weighted
/// by 1/d², each sub-histogram scaled to sum to 100.
void weight_spfh(const std::vector<float>& spfh, const pcl::Indices& found, const std::vector<float>& d2,
                 float* out) {
  std::fill(out, out + kSpfh, 0.0f);
  double sum[3] = {0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < found.size(); ++k) {
    if (d2[k] == 0) continue;
    const float weight = 1.0f / d2[k];
    const float* row = &spfh[static_cast<std::size_t>(found[k]) * kSpfh];
    for (int f = 0; f < 3; ++f) {
      for (int b = f * kBins; b < (f + 1) * kBins; ++b) {
        const float value = row[b] * weight;
        sum[f] += value;
        out[b] += value;
      }
    }
  }
  for (int f = 0; f < 3; ++f) {
    if (sum[f] != 0) sum[f] = 100.0 / sum[f];
    for (int b = f * kBins; b < (f + 1) * kBins; ++b) out[b] = static_cast<float>(out[b] * sum[f]);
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
    return [&, mine, set = LocalSet(), candidates = PairCandidates(),
            bins = std::vector<PairBin>()](std::size_t i) mutable {
      count_segment(segmentation, i, radius, *mine, set, candidates, bins);
    };
  });
  Counts& total = *partial.front();
  for (std::size_t t = 1; t < partial.size(); ++t) total.add(*partial[t]);
  // PCL's SPFH scale: each pair adds 100 / (neighbours) to its bins.
  std::vector<float> spfh(v_count * kSpfh, 0.0f);
  for (std::size_t v = 0; v < v_count; ++v) {
    if (total.neighbours[v] == 0) continue;
    const float incr = 100.0f / static_cast<float>(total.neighbours[v]);
    for (int k = 0; k < kSpfh; ++k) spfh[v * kSpfh + k] = incr * static_cast<float>(total.bins[v * kSpfh + k]);
  }
  // Pass 2: PCL's 1/d² weighting of the SPFHs around each centroid.
  Eigen::MatrixXf out = Eigen::MatrixXf::Zero(kSpfh, static_cast<Eigen::Index>(n));
  parallel_for(n, threads, [&] {
    return [&, local = pcl::Indices(), found = pcl::Indices(), d2 = std::vector<float>()](std::size_t i) mutable {
      neighbourhood(segmentation, i, local);
      within(segmentation, local, segmentation.segments[i].centroid, radius, found, d2);
      if (found.empty()) return;
      float h[kSpfh];
      weight_spfh(spfh, found, d2, h);
      for (int k = 0; k < kSpfh; ++k) {
        out(k, static_cast<Eigen::Index>(i)) = std::isfinite(h[k]) ? std::min(h[k] / 100.0f, 1.0f) : 0.0f;
      }
    };
  });
  return out;
}

}  // namespace affmap::engine::perception::internal
