#pragma once
/// @file
/// An 8-bit RGB image (the camera's view, e.g. of the button panel's screen).
/// Plain values; perception wraps it as a cv::Mat without copying.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace affmap::core {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

/// Row-major, 3 bytes per pixel (R, G, B), no padding.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0) {}

  bool empty() const { return width <= 0 || height <= 0; }
  Rgb at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
  void set(int x, int y, Rgb c) {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    rgb[i] = c.r;
    rgb[i + 1] = c.g;
    rgb[i + 2] = c.b;
  }
};

}  // namespace affmap::core
