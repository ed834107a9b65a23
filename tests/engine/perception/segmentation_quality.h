#pragma once
/// @file
/// Supervoxel quality against per-point ground-truth labels.

#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

#include "engine/core/segmentation.h"

namespace affmap::engine::perception::testing {

struct Quality {
  /// Neubert & Protzel's corrected under-segmentation error:
  /// (1/N) Σ_g Σ_{s∩g≠∅} min(|s∩g|, |s∖g|), over the N labelled points in
  /// a segment. 0 = every segment inside one ground-truth region.
  double undersegmentation_error = 0;
  /// Fraction of segments with ≥ 90% of their labelled points from one region.
  double pure_fraction = 0;
  std::size_t segments = 0;
};

/// @param truth ground-truth region of every input point (0 = unknown, ignored)
inline Quality quality(const core::Segmentation& s, const std::vector<std::uint32_t>& truth) {
  Quality q;
  std::size_t n = 0, pure = 0;
  double leak = 0;
  for (const core::Segment& seg : s.segments) {
    std::map<std::uint32_t, std::size_t> counts;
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
    n += total;
    pure += best >= 0.9 * total;
    ++q.segments;
  }
  q.undersegmentation_error = n ? leak / static_cast<double>(n) : 0;
  q.pure_fraction = q.segments ? static_cast<double>(pure) / static_cast<double>(q.segments) : 0;
  return q;
}

}  // namespace affmap::engine::perception::testing
