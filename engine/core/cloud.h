#pragma once
/// @file
/// An RGB-D point cloud as the engine sees it: plain values, no PCL in this
/// header (perception converts to PCL types inside its own files).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace affmap::core {

/// One point: position in metres in the cloud's frame, 8-bit sRGB colour.
/// A point with a non-finite coordinate is a missing return (organised
/// clouds keep it so that the grid stays intact).
struct Point {
  float x = NAN, y = NAN, z = NAN;
  std::uint8_t r = 0, g = 0, b = 0;

  bool valid() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(z); }
};

/// Points, organised (a width × height grid, row-major, as a depth camera
/// gives it) or not (height 1).
struct Cloud {
  std::uint32_t width = 0;
  std::uint32_t height = 1;
  std::vector<Point> points;
  /// Optional per-point labels (e.g. mOSD's object labels, or the
  /// simulator's object ids): empty, or one per point.
  std::vector<std::uint32_t> labels;
  /// Frame of the coordinates; the camera's optical frame unless said.
  std::string frame_id = "camera";

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool organised() const { return height > 1; }
  bool has_labels() const { return !labels.empty(); }
  /// Number of points with finite coordinates.
  std::size_t valid_count() const;
  /// Checks width × height == size() and labels' size.
  /// @throw affmap::Error naming the inconsistency
  void validate() const;
};

}  // namespace affmap::core
