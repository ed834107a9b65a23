#include "engine/perception/features.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"
#include "engine/perception/internal/lab_bins.h"
#include "engine/perception/internal/local_fpfh.h"
#include "engine/perception/internal/parallel.h"

namespace affmap::engine::perception {
namespace {

using core::show;


void check_fits(const core::Cloud& cloud, const core::Segmentation& segmentation) {
  if (segmentation.voxel_normals.size() != segmentation.voxels.size()) {
    throw Error("segmentation has " + std::to_string(segmentation.voxel_normals.size()) +
                " voxel normals for " + std::to_string(segmentation.voxels.size()) +
                " voxels; describe() needs VCCS normals");
  }
  if (segmentation.adjacency.size() != segmentation.segments.size()) {
    throw Error("segmentation has an adjacency list for " +
                std::to_string(segmentation.adjacency.size()) + " of " +
                std::to_string(segmentation.segments.size()) + " segments");
  }
  for (const core::Segment& s : segmentation.segments) {
    for (std::uint32_t i : s.point_indices) {
      if (i >= cloud.size()) {
        throw Error("segment " + std::to_string(s.id) + " has point index " + std::to_string(i) +
                    " but the cloud has " + std::to_string(cloud.size()) + " points");
      }
    }
    for (std::uint32_t v : s.voxel_indices) {
      if (v >= segmentation.voxels.size()) {
        throw Error("segment " + std::to_string(s.id) + " has voxel index " + std::to_string(v) +
                    " out of range");
      }
    }
  }
}

/// The Lab bins of recently seen colours, per thread: neighbouring points of
/// a supervoxel often repeat a colour. A direct-mapped cache of
/// internal::lab_bins()'s results (so the bins are exactly the uncached
/// ones), 4096 slots of 8 bytes: 32 KiB, in L1.
class LabBinCache {
 public:
  /// lab_bins(r, g, b).
  std::uint32_t bins(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    const std::uint32_t key = static_cast<std::uint32_t>(r) << 16 | static_cast<std::uint32_t>(g) << 8 | b;
    std::uint64_t& e = entries_[(key * 2654435761u) >> (32 - kBits)];
    if (static_cast<std::uint32_t>(e) != key) e = static_cast<std::uint64_t>(internal::lab_bins(r, g, b)) << 32 | key;
    return static_cast<std::uint32_t>(e >> 32);
  }

 private:
  static constexpr int kBits = 12;
  // Keys are below 2^24: an all-ones slot is empty.
  std::array<std::uint64_t, 1u << kBits> entries_ = [] {
    std::array<std::uint64_t, 1u << kBits> a{};
    a.fill(~std::uint64_t{0});
    return a;
  }();
};

}  // namespace

void FeatureOptions::validate() const {
  core::check_range("feature", "fpfh_radius", fpfh_radius, 0.005f, 1.0f);
  core::check_range("feature", "threads", threads, 1, 64);
}

nlohmann::json to_json(const FeatureOptions& o) {
  return {{"fpfh_radius", core::as_written(o.fpfh_radius)}, {"threads", core::as_written(o.threads)}};
}

FeatureOptions feature_options_from_json(const nlohmann::json& json) {
  FeatureOptions o;
  core::read_options(json, "feature",
                     {{"fpfh_radius", &o.fpfh_radius}, {"threads", core::OptionField::Integer{&o.threads, 1, 64}}});
  o.validate();
  return o;
}

Eigen::VectorXf lab_histogram(const core::Cloud& cloud, const std::vector<std::uint32_t>& indices) {
  thread_local LabBinCache cache;
  Eigen::VectorXf h = Eigen::VectorXf::Zero(3 * kLabBins);
  const std::size_t n = indices.empty() ? cloud.size() : indices.size();
  if (n == 0) return h;
  for (std::size_t k = 0; k < n; ++k) {
    const core::Point& p = cloud.points[indices.empty() ? k : indices[k]];
    const std::uint32_t bins = cache.bins(p.r, p.g, p.b);
    h[bins & 0xFFu] += 1.0f;
    h[kLabBins + (bins >> 8 & 0xFFu)] += 1.0f;
    h[2 * kLabBins + (bins >> 16)] += 1.0f;
  }
  return h / static_cast<float>(n);
}


Eigen::MatrixXf describe(const core::Cloud& cloud, const core::Segmentation& segmentation,
                         const FeatureOptions& options) {
  options.validate();
  check_fits(cloud, segmentation);
  const std::size_t n = segmentation.segments.size();
  Eigen::MatrixXf features = Eigen::MatrixXf::Zero(kFeatureDimension, static_cast<Eigen::Index>(n));
  internal::parallel_for(n, options.threads, [&] {
    return [&](std::size_t i) {
      const core::Segment& s = segmentation.segments[i];
      features.col(static_cast<Eigen::Index>(i)).segment(kLabOffset, 3 * kLabBins) =
          s.point_indices.empty() ? lab_histogram(segmentation.voxels, s.voxel_indices)
                                  : lab_histogram(cloud, s.point_indices);
    };
  });
  features.block(kFpfhOffset, 0, kFpfhSize, static_cast<Eigen::Index>(n)) =
      internal::local_fpfh(segmentation, options.fpfh_radius, options.threads);
  return features;
}

}  // namespace affmap::engine::perception
