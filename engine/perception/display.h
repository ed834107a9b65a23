#pragma once
/// @file
/// Clouds coloured for display and export (save_cloud() writes them), and a
/// top-view PNG of a cloud.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/core/cloud.h"
#include "engine/core/image.h"
#include "engine/core/segmentation.h"
#include "engine/perception/affordances_map.h"

namespace affmap::engine::perception {

/// A fixed, well-spread colour for a segment id (golden-ratio hues).
core::Rgb segment_colour(std::uint32_t id);

/// The colour of a weight in [0, 1] (clamped) on the maps' ramp: blue (0) →
/// white (0.5) → red (1), through light blue and orange.
core::Rgb weight_colour(float weight);

/// The input cloud (same points, order and organisation) coloured by
/// supervoxel, with labels = supervoxel id + 1 (0 for points in none, which
/// are black).
/// @throw affmap::Error when the segmentation does not fit the cloud
core::Cloud colour_by_segment(const core::Cloud& cloud, const core::Segmentation& segmentation);

/// Coloured by a per-segment weight in [0, 1] on a blue → red ramp; points
/// in no segment keep their colour at a third of its brightness. Labels are
/// the segment id + 1 (0 for none).
/// @throw affmap::Error when the sizes do not fit
core::Cloud colour_by_weight(const core::Cloud& cloud, const core::Segmentation& segmentation,
                             const Eigen::VectorXf& weights);

/// Coloured by an affordances map's per-segment colours; points in no
/// segment as in colour_by_weight.
/// @throw affmap::Error when the sizes do not fit
core::Cloud colour_by_map(const core::Cloud& cloud, const core::Segmentation& segmentation,
                          const AffordancesMap& map);

/// An orthographic view from above the camera (down its −y axis): image x
/// is the camera's x, image rows the depth z (far at the top); the point
/// nearest the viewer (smallest y) wins a pixel. Empty pixels are black.
/// @param pixel_size metres per pixel, (0, 1]
/// @throw affmap::Error when the cloud has no valid point or the image would
///        exceed 8192 pixels a side
core::Image top_view(const core::Cloud& cloud, float pixel_size = 0.004f);

/// The camera's view of an organised cloud coloured for display: each valid
/// point's colour at its own pixel; a pixel without one shows `background`
/// (the camera's RGB image, used when it has the cloud's size) at a third
/// of its brightness, else black.
/// @throw affmap::Error when the cloud is not organised
core::Image camera_view(const core::Cloud& coloured, const core::Image* background = nullptr);

/// One entry of a legend: a colour swatch and its name.
struct LegendEntry {
  core::Rgb colour;
  std::string name;
};

/// `view` with a legend strip below it: a title, then the weight ramp from
/// 0 to 1 (blue → red, weight_colour()) with its ticks when `entries` is
/// empty, else one swatch per entry.
core::Image with_legend(const core::Image& view, const std::string& title,
                        const std::vector<LegendEntry>& entries = {});

/// Writes an image as PNG (OpenCV).
/// @throw affmap::Error when the image is empty or cannot be written, naming the path
void write_png(const std::string& path, const core::Image& image);

/// Reads an 8-bit colour image (PNG, JPEG, ...: OpenCV) as RGB.
/// @throw affmap::Error when the file is missing or not an image, naming the path
core::Image read_image(const std::string& path);

}  // namespace affmap::engine::perception
