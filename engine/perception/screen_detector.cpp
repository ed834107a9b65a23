#include "engine/perception/screen_detector.h"

#include <opencv2/core.hpp>

#include "engine/core/error.h"
#include "engine/perception/internal/screen_pixels.h"

namespace affmap::engine::perception {
namespace {

std::string describe(const ScreenRegion& r) {
  return "x " + std::to_string(r.x) + ", y " + std::to_string(r.y) + ", " + std::to_string(r.width) +
         "x" + std::to_string(r.height);
}

}  // namespace

std::string_view to_string(ScreenState state) {
  switch (state) {
    case ScreenState::red: return "red";
    case ScreenState::green: return "green";
    default: return "unknown";
  }
}

ScreenReading read_screen(const core::Image& image, const ScreenOptions& options) {
  options.validate();
  if (image.empty() || image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    throw Error("screen detector needs an RGB image, got an empty or inconsistent one");
  }
  const ScreenRegion& r = options.region;
  if (!r.is_set()) {
    throw Error("screen detector option region is not set: give the status rectangle's "
                "{x, y, width, height} in image pixels");
  }
  if (r.x + r.width > image.width || r.y + r.height > image.height) {
    throw Error("screen region " + describe(r) + " is not inside the " + std::to_string(image.width) +
                "x" + std::to_string(image.height) + " image");
  }
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  const cv::Mat hsv = internal::screen_hsv(rgb(cv::Rect(r.x, r.y, r.width, r.height)).clone(), options.median_aperture);
  std::size_t red = 0, green = 0;
  for (int v = 0; v < hsv.rows; ++v) {
    for (int u = 0; u < hsv.cols; ++u) {
      const ScreenState s = internal::pixel_class(hsv.at<cv::Vec3f>(v, u), options);
      red += s == ScreenState::red;
      green += s == ScreenState::green;
    }
  }
  ScreenReading reading;
  const float total = static_cast<float>(r.width) * static_cast<float>(r.height);
  reading.red = static_cast<float>(red) / total;
  reading.green = static_cast<float>(green) / total;
  if (reading.red >= options.min_fraction && reading.red >= options.dominance * reading.green) {
    reading.state = ScreenState::red;
  } else if (reading.green >= options.min_fraction && reading.green >= options.dominance * reading.red) {
    reading.state = ScreenState::green;
  }
  return reading;
}

}  // namespace affmap::engine::perception
