#include "engine/perception/screen_detector.h"

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/error.h"

namespace affmap::engine::perception {
namespace {

std::string show(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

void check_range(const char* name, double value, double lo, double hi, bool open_lo = false) {
  if (!((open_lo ? value > lo : value >= lo) && value <= hi)) {
    throw Error(std::string("screen detector option ") + name + " must be in " + (open_lo ? "(" : "[") +
                show(lo) + ", " + show(hi) + "], got " + show(value));
  }
}

std::string describe(const ScreenRegion& r) {
  return "x " + std::to_string(r.x) + ", y " + std::to_string(r.y) + ", " + std::to_string(r.width) +
         "x" + std::to_string(r.height);
}

/// Hue distance in degrees on the circle.
float hue_distance(float a, float b) {
  const float d = std::fabs(a - b);
  return std::min(d, 360.0f - d);
}

}  // namespace

void ScreenOptions::validate() const {
  const bool unset = region.x == 0 && region.y == 0 && region.width == 0 && region.height == 0;
  if (!unset && (region.width <= 0 || region.height <= 0 || region.x < 0 || region.y < 0)) {
    throw Error("screen detector option region must have x, y >= 0 and a positive size, got " +
                describe(region));
  }
  check_range("min_saturation", min_saturation, 0, 1);
  check_range("min_value", min_value, 0, 1);
  check_range("red_hue_tolerance", red_hue_tolerance, 1, 60);
  check_range("green_hue_tolerance", green_hue_tolerance, 1, 60);
  check_range("min_fraction", min_fraction, 0, 1, true);
  check_range("dominance", dominance, 1, 100);
  if (median_aperture != 1 && median_aperture != 3 && median_aperture != 5 && median_aperture != 7) {
    throw Error("screen detector option median_aperture must be 1, 3, 5 or 7, got " +
                std::to_string(median_aperture));
  }
}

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
  if (r.width == 0 && r.height == 0) {
    throw Error("screen detector option region is not set: give the status rectangle's "
                "{x, y, width, height} in image pixels");
  }
  if (r.x + r.width > image.width || r.y + r.height > image.height) {
    throw Error("screen region " + describe(r) + " is not inside the " + std::to_string(image.width) +
                "x" + std::to_string(image.height) + " image");
  }
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat roi = rgb(cv::Rect(r.x, r.y, r.width, r.height)).clone();
  if (options.median_aperture > 1) cv::medianBlur(roi, roi, options.median_aperture);
  cv::Mat hsv;
  roi.convertTo(roi, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(roi, hsv, cv::COLOR_RGB2HSV);  // float: H in [0, 360), S, V in [0, 1]
  std::size_t red = 0, green = 0;
  for (int v = 0; v < hsv.rows; ++v) {
    for (int u = 0; u < hsv.cols; ++u) {
      const cv::Vec3f p = hsv.at<cv::Vec3f>(v, u);
      if (p[1] < options.min_saturation || p[2] < options.min_value) continue;
      if (hue_distance(p[0], 0.0f) <= options.red_hue_tolerance) ++red;
      else if (hue_distance(p[0], 120.0f) <= options.green_hue_tolerance) ++green;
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

nlohmann::json to_json(const ScreenOptions& o) {
  return {{"region", {{"x", o.region.x}, {"y", o.region.y}, {"width", o.region.width}, {"height", o.region.height}}},
          {"min_saturation", o.min_saturation},
          {"min_value", o.min_value},
          {"red_hue_tolerance", o.red_hue_tolerance},
          {"green_hue_tolerance", o.green_hue_tolerance},
          {"min_fraction", o.min_fraction},
          {"dominance", o.dominance},
          {"median_aperture", o.median_aperture}};
}

namespace {

ScreenRegion region_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("screen detector option region must be an object {x, y, width, height}");
  ScreenRegion r;
  for (const auto& [key, value] : json.items()) {
    int* target = key == "x" ? &r.x : key == "y" ? &r.y : key == "width" ? &r.width
                : key == "height" ? &r.height : nullptr;
    if (!target) throw Error("unknown screen region key \"" + key + "\" (expected x, y, width, height)");
    if (!value.is_number_integer()) throw Error("screen region key " + key + " must be an integer");
    *target = static_cast<int>(std::max<long long>(-1, std::min<long long>(value.get<long long>(), 1 << 20)));
  }
  return r;
}

}  // namespace

ScreenOptions screen_options_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("screen detector options must be a JSON object");
  ScreenOptions o;
  for (const auto& [key, value] : json.items()) {
    float* target = key == "min_saturation"        ? &o.min_saturation
                    : key == "min_value"           ? &o.min_value
                    : key == "red_hue_tolerance"   ? &o.red_hue_tolerance
                    : key == "green_hue_tolerance" ? &o.green_hue_tolerance
                    : key == "min_fraction"        ? &o.min_fraction
                    : key == "dominance"           ? &o.dominance
                                                   : nullptr;
    if (target) {
      if (!value.is_number()) throw Error("screen detector option " + key + " must be a number");
      *target = value.get<float>();
    } else if (key == "region") {
      o.region = region_from_json(value);
    } else if (key == "median_aperture") {
      if (!value.is_number_integer()) throw Error("screen detector option median_aperture must be an integer");
      o.median_aperture = static_cast<int>(std::max<long long>(-1, std::min<long long>(value.get<long long>(), 99)));
    } else {
      throw Error("unknown screen detector option \"" + key +
                  "\" (expected region, min_saturation, min_value, red_hue_tolerance, "
                  "green_hue_tolerance, min_fraction, dominance, median_aperture)");
    }
  }
  o.validate();
  return o;
}

}  // namespace affmap::engine::perception
