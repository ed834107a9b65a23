#include "engine/perception/segmentation_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "engine/core/error.h"

namespace affmap::engine::perception {
namespace {

/// Per-segment region counts: under-segmentation, purity, coverage.
void region_figures(const core::Segmentation& s, const std::vector<std::uint32_t>& truth,
                    SegmentationQuality& q) {
  std::size_t in_segments = 0, pure = 0, majority = 0;
  double leak = 0;
  std::map<std::uint32_t, std::size_t> counts;
  for (const core::Segment& seg : s.segments) {
    counts.clear();
    std::size_t total = 0;
    for (std::uint32_t i : seg.point_indices) {
      if (truth[i] == 0) continue;
      ++counts[truth[i]];
      ++total;
    }
    if (total == 0) continue;
    std::size_t best = 0;
    for (const auto& [region, c] : counts) {
      best = std::max(best, c);
      leak += static_cast<double>(std::min(c, total - c));
    }
    in_segments += total;
    majority += best;
    pure += 10 * best >= 9 * total;
    ++q.segments;
  }
  const auto labelled = static_cast<std::size_t>(
      std::count_if(truth.begin(), truth.end(), [](std::uint32_t t) { return t != 0; }));
  const auto n = static_cast<double>(in_segments);
  q.undersegmentation_error = in_segments ? leak / n : 0.0;
  q.purity = in_segments ? static_cast<double>(majority) / n : 0.0;
  q.pure_fraction = q.segments ? static_cast<double>(pure) / static_cast<double>(q.segments) : 0.0;
  q.coverage = labelled ? n / static_cast<double>(labelled) : 0.0;
}

/// Chebyshev dilation of a binary grid by `r` (a separable max filter).
std::vector<std::uint8_t> dilate(const std::vector<std::uint8_t>& in, int w, int h, int r) {
  std::vector<std::uint8_t> rows(in.size(), 0), out(in.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!in[static_cast<std::size_t>(y) * w + x]) continue;
      for (int k = std::max(0, x - r); k <= std::min(w - 1, x + r); ++k) rows[static_cast<std::size_t>(y) * w + k] = 1;
    }
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!rows[static_cast<std::size_t>(y) * w + x]) continue;
      for (int k = std::max(0, y - r); k <= std::min(h - 1, y + r); ++k) out[static_cast<std::size_t>(k) * w + x] = 1;
    }
  }
  return out;
}

double boundary_recall(const core::Segmentation& s, const std::vector<std::uint32_t>& truth, int w, int h,
                       int tolerance) {
  std::vector<std::int32_t> id(truth.size(), -1);
  for (const core::Segment& seg : s.segments) {
    for (std::uint32_t i : seg.point_indices) id[i] = static_cast<std::int32_t>(seg.id);
  }
  std::vector<std::uint8_t> edge(truth.size(), 0);
  std::size_t boundary = 0, found = 0;
  std::vector<std::size_t> truth_edges;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const std::size_t right = i + 1, down = i + w;
      if (x + 1 < w && id[right] != id[i]) edge[i] = edge[right] = 1;
      if (y + 1 < h && id[down] != id[i]) edge[i] = edge[down] = 1;
      if (truth[i] == 0) continue;
      const bool differs = (x + 1 < w && truth[right] != 0 && truth[right] != truth[i]) ||
                           (y + 1 < h && truth[down] != 0 && truth[down] != truth[i]) ||
                           (x > 0 && truth[i - 1] != 0 && truth[i - 1] != truth[i]) ||
                           (y > 0 && truth[i - w] != 0 && truth[i - w] != truth[i]);
      if (differs) truth_edges.push_back(i);
    }
  }
  const std::vector<std::uint8_t> near = dilate(edge, w, h, tolerance);
  for (std::size_t i : truth_edges) {
    ++boundary;
    found += near[i];
  }
  return boundary ? static_cast<double>(found) / static_cast<double>(boundary) : 1.0;
}

}  // namespace

SegmentationQuality segmentation_quality(const core::Segmentation& segmentation,
                                         const std::vector<std::uint32_t>& truth, std::uint32_t width,
                                         std::uint32_t height, int tolerance) {
  if (static_cast<std::size_t>(width) * height != truth.size()) {
    throw Error("segmentation quality: " + std::to_string(truth.size()) + " labels for a " +
                std::to_string(width) + " × " + std::to_string(height) + " cloud");
  }
  for (const core::Segment& seg : segmentation.segments) {
    for (std::uint32_t i : seg.point_indices) {
      if (i >= truth.size()) {
        throw Error("segmentation quality: segment " + std::to_string(seg.id) + " has point index " +
                    std::to_string(i) + " but there are " + std::to_string(truth.size()) + " labels");
      }
    }
  }
  SegmentationQuality q;
  region_figures(segmentation, truth, q);
  q.boundary_recall = height > 1 ? boundary_recall(segmentation, truth, static_cast<int>(width),
                                                   static_cast<int>(height), tolerance)
                                 : std::numeric_limits<double>::quiet_NaN();
  return q;
}

}  // namespace affmap::engine::perception
