#include "engine/perception/internal/local_fpfh.h"

#include <algorithm>
#include <cmath>

#include <pcl/features/fpfh.h>

#include "engine/perception/internal/parallel.h"

namespace affmap::engine::perception::internal {
namespace {

using Estimator = pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33>;
constexpr int kBins = 11;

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

/// The members of `candidates` within `radius` of `at`, with squared distances.
void within(const pcl::PointCloud<pcl::PointXYZ>& cloud, const pcl::Indices& candidates,
            const Eigen::Vector3f& at, float radius, pcl::Indices& found, std::vector<float>& d2) {
  found.clear();
  d2.clear();
  const float r2 = radius * radius;
  for (pcl::index_t u : candidates) {
    const float d = (cloud[u].getVector3fMap() - at).squaredNorm();
    if (d <= r2) {
      found.push_back(u);
      d2.push_back(d);
    }
  }
}

}  // namespace

Eigen::MatrixXf local_fpfh(const core::Segmentation& segmentation, float radius, int threads) {
  const std::size_t n = segmentation.segments.size();
  const std::size_t v_count = segmentation.voxels.size();
  pcl::PointCloud<pcl::PointXYZ> voxels;
  pcl::PointCloud<pcl::Normal> normals;
  voxels.resize(v_count);
  normals.resize(v_count);
  for (std::size_t v = 0; v < v_count; ++v) {
    const core::Point& p = segmentation.voxels.points[v];
    const Eigen::Vector3f& nv = segmentation.voxel_normals[v];
    voxels[v] = pcl::PointXYZ(p.x, p.y, p.z);
    normals[v] = pcl::Normal(nv.x(), nv.y(), nv.z());
  }
  // SPFH rows: voxel v's row is v. Each segment writes only its own voxels' rows.
  Eigen::MatrixXf f1 = Eigen::MatrixXf::Zero(static_cast<Eigen::Index>(v_count), kBins);
  Eigen::MatrixXf f2 = f1, f3 = f1;
  parallel_for(n, threads, [&] {
    return [&, estimator = Estimator(), found = pcl::Indices(), d2 = std::vector<float>()](
               std::size_t i) mutable {
      const pcl::Indices local = local_voxels(segmentation, i);
      for (std::uint32_t v : segmentation.segments[i].voxel_indices) {
        within(voxels, local, voxels[v].getVector3fMap(), radius, found, d2);
        if (found.size() < 2) continue;
        estimator.computePointSPFHSignature(voxels, normals, static_cast<pcl::index_t>(v),
                                            static_cast<int>(v), found, f1, f2, f3);
      }
    };
  });
  Eigen::MatrixXf out = Eigen::MatrixXf::Zero(3 * kBins, static_cast<Eigen::Index>(n));
  parallel_for(n, threads, [&] {
    return [&, estimator = Estimator(), found = pcl::Indices(), d2 = std::vector<float>(),
            h = Eigen::VectorXf()](std::size_t i) mutable {
      within(voxels, local_voxels(segmentation, i), segmentation.segments[i].centroid, radius,
             found, d2);
      if (found.empty()) return;
      estimator.weightPointSPFHSignature(f1, f2, f3, found, d2, h);
      for (int k = 0; k < 3 * kBins; ++k) {
        out(k, static_cast<Eigen::Index>(i)) = std::isfinite(h[k]) ? std::min(h[k] / 100.0f, 1.0f) : 0.0f;
      }
    };
  });
  return out;
}

}  // namespace affmap::engine::perception::internal
