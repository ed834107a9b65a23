#include "engine/perception/internal/pair_bins.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "engine/perception/cloud_io.h"
#include "engine/perception/supervoxels.h"
#include "tests/engine/perception/real_data.h"

namespace affmap::engine::perception::internal {
namespace {

using testing::real_data;

bool same(const PairBin& a, const PairBin& b) {
  return a.valid == b.valid && (!a.valid || (a.theta == b.theta && a.alpha == b.alpha && a.phi == b.phi));
}

/// Every candidate of pair_bins() against PCL's own route; returns mismatches.
std::size_t mismatches(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const PairCandidates& c,
                       std::vector<PairBin>& bins) {
  pair_bins(p1, n1, c, bins);
  std::size_t bad = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const PairBin ref = exact_pair_bin(p1, n1, Eigen::Vector3f(c.x[k], c.y[k], c.z[k]),
                                       Eigen::Vector3f(c.nx[k], c.ny[k], c.nz[k]));
    bad += !same(bins[k], ref);
  }
  return bad;
}

TEST(PairBins, ApproxAtan2IsWithinAMicroradian) {
  double worst = 0;
  for (int i = 0; i <= 200000; ++i) {
    const double a = -M_PI + 2 * M_PI * i / 200000.0;
    for (float r : {1e-3f, 1.0f, 7.0f}) {
      const float y = r * static_cast<float>(std::sin(a)), x = r * static_cast<float>(std::cos(a));
      worst = std::max(worst, std::abs(static_cast<double>(approx_atan2(y, x)) - std::atan2(double(y), double(x))));
    }
  }
  std::printf("[ measured ] approx_atan2 max error %.3g rad\n", worst);
  // The kernel sends pairs within 1e-3 bin (5.7e-4 rad) of a θ bin edge to PCL.
  EXPECT_LT(worst, 1e-6);
}

TEST(PairBins, RandomAndDegeneratePairsMatchPcl) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> pos(-0.05f, 0.05f), dir(-1.0f, 1.0f);
  auto unit = [&] {
    Eigen::Vector3f n(dir(rng), dir(rng), dir(rng));
    return Eigen::Vector3f(n.normalized());
  };
  PairCandidates c;
  std::vector<PairBin> bins;
  std::size_t bad = 0, pairs = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3f p1(pos(rng), pos(rng), 1.0f + pos(rng));
    const Eigen::Vector3f n1 = unit();
    c.clear();
    for (int k = 0; k < 400; ++k) {
      const Eigen::Vector3f p2(pos(rng), pos(rng), 1.0f + pos(rng));
      c.push(p2.x(), p2.y(), p2.z(), unit());
    }
    c.push(p1.x(), p1.y(), p1.z(), unit());                          // coincident points
    const Eigen::Vector3f along = p1 + 0.01f * n1;                  // d parallel to n1
    c.push(along.x(), along.y(), along.z(), n1);
    c.push(along.x(), along.y(), along.z(), -n1);
    const Eigen::Vector3f side = p1 + 0.02f * n1.unitOrthogonal();  // a plane: θ = 0, ties
    c.push(side.x(), side.y(), side.z(), n1);
    c.push(side.x(), side.y(), side.z(), -n1);                      // θ = ±π
    c.push(side.x(), side.y(), side.z(), n1 * 1.0000001f);          // |n| a hair above 1
    bad += mismatches(p1, n1, c, bins);
    pairs += c.size();
  }
  EXPECT_EQ(bad, 0u) << "of " << pairs << " pairs";
}

TEST(PairBins, EveryPairOfRealFramesMatchesPcl) {
  AFFMAP_REQUIRE_REAL_DATA();
  for (const char* name : {"learn6", "learn33"}) {
    SCOPED_TRACE(name);
    const core::Segmentation s = segment(load_cloud(real_data(std::string("mosd/") + name + ".pcd")), {});
    PairCandidates c;
    std::vector<PairBin> bins;
    std::size_t bad = 0, pairs = 0, valid = 0;
    // The pairs local_fpfh evaluates: v in segment i, u in i or a neighbour, u > v, within 5 cm.
    for (const core::Segment& seg : s.segments) {
      std::vector<std::uint32_t> local = seg.voxel_indices;
      for (std::uint32_t j : s.adjacency[seg.id]) {
        local.insert(local.end(), s.segments[j].voxel_indices.begin(), s.segments[j].voxel_indices.end());
      }
      for (std::uint32_t v : seg.voxel_indices) {
        const core::Point& pv = s.voxels.points[v];
        c.clear();
        for (std::uint32_t u : local) {
          const core::Point& pu = s.voxels.points[u];
          const Eigen::Vector3f d(pu.x - pv.x, pu.y - pv.y, pu.z - pv.z);
          if (u > v && d.squaredNorm() <= 0.05f * 0.05f) c.push(pu.x, pu.y, pu.z, s.voxel_normals[u]);
        }
        bad += mismatches(Eigen::Vector3f(pv.x, pv.y, pv.z), s.voxel_normals[v], c, bins);
        pairs += c.size();
        for (const PairBin& b : bins) valid += b.valid;
      }
    }
    std::printf("[ measured ] %s: %zu pairs (%zu valid), %zu differ from PCL\n", name, pairs, valid, bad);
    EXPECT_GT(pairs, 500000u);
    EXPECT_EQ(bad, 0u);
  }
}

}  // namespace
}  // namespace affmap::engine::perception::internal
