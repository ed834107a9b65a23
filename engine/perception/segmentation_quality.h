#pragma once
/// @file
/// How well supervoxels respect ground-truth regions (per-point labels, e.g.
/// mOSD's objects): the figures that compare two segmenters on the same
/// frames (tests, scripts/bench perception).

#include <cstdint>
#include <vector>

#include "engine/core/segmentation.h"

namespace affmap::engine::perception {

struct SegmentationQuality {
  /// Segments with at least one labelled point.
  std::size_t segments = 0;
  /// Neubert & Protzel's corrected under-segmentation error,
  /// (1/N) Σ_s Σ_g min(|s∩g|, |s∖g|) over the N labelled points in a
  /// segment: 0 when every segment lies inside one region.
  double undersegmentation_error = 0;
  /// Fraction of segments with ≥ 90 % of their labelled points in one region.
  double pure_fraction = 0;
  /// Achievable segmentation accuracy: the fraction of labelled points in a
  /// segment that lie in their segment's majority region.
  double purity = 0;
  /// Fraction of the labelled points that are in a segment.
  double coverage = 0;
  /// Fraction of ground-truth boundary pixels (a labelled pixel with a
  /// 4-neighbour of another region) within `tolerance` pixels (Chebyshev) of
  /// a segment boundary pixel (a pixel with a 4-neighbour in another segment
  /// or in none); NaN for an unorganised cloud.
  double boundary_recall = 0;
};

/// @param truth region of every point of the segmented cloud, 0 = unknown
///        (ignored)
/// @param width, height the cloud's grid (height 1: unorganised)
/// @param tolerance boundary recall's tolerance, pixels
/// @throw affmap::Error when truth's size is not width × height or a segment
///        has a point index outside it
SegmentationQuality segmentation_quality(const core::Segmentation& segmentation,
                                         const std::vector<std::uint32_t>& truth, std::uint32_t width,
                                         std::uint32_t height, int tolerance = 2);

}  // namespace affmap::engine::perception
