#pragma once
/// @file
/// The screen detector's pixel classes, shared by read_screen() and
/// locate_screen() so that what the locator finds is what the reader reads.
/// Includes OpenCV: for perception's .cpp files only.

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/perception/screen_detector.h"

namespace affmap::engine::perception::internal {

/// Hue distance in degrees on the circle.
inline float hue_distance(float a, float b) {
  const float d = std::fabs(a - b);
  return std::min(d, 360.0f - d);
}

/// `rgb` (8-bit, 3 channels) median-filtered, as float HSV: H in [0, 360),
/// S and V in [0, 1].
inline cv::Mat screen_hsv(const cv::Mat& rgb, int median_aperture) {
  cv::Mat filtered = median_aperture > 1 ? cv::Mat() : rgb.clone();
  if (median_aperture > 1) cv::medianBlur(rgb, filtered, median_aperture);
  cv::Mat hsv;
  filtered.convertTo(filtered, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(filtered, hsv, cv::COLOR_RGB2HSV);
  return hsv;
}

/// red, green, or unknown (not saturated or bright enough, or another hue).
inline ScreenState pixel_class(const cv::Vec3f& hsv, const ScreenOptions& o) {
  if (hsv[1] < o.min_saturation || hsv[2] < o.min_value) return ScreenState::unknown;
  if (hue_distance(hsv[0], 0.0f) <= o.red_hue_tolerance) return ScreenState::red;
  if (hue_distance(hsv[0], 120.0f) <= o.green_hue_tolerance) return ScreenState::green;
  return ScreenState::unknown;
}

/// An 8-bit RGB pixel as float HSV, by OpenCV's float RGB → HSV formula
/// (H in [0, 360), S and V in [0, 1]): the class of a pixel without a
/// float copy of the whole image.
inline cv::Vec3f hsv_of(const std::uint8_t* rgb) {
  const float r = rgb[0] / 255.0f, g = rgb[1] / 255.0f, b = rgb[2] / 255.0f;
  const float v = std::max({r, g, b}), range = v - std::min({r, g, b});
  const float s = range / (std::fabs(v) + FLT_EPSILON);
  const float k = 60.0f / (range + FLT_EPSILON);
  float h = v == r ? (g - b) * k : v == g ? (b - r) * k + 120.0f : (r - g) * k + 240.0f;
  if (h < 0) h += 360.0f;
  return {h, s, v};
}

}  // namespace affmap::engine::perception::internal
