#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"
#include "engine/perception/screen_detector.h"

namespace affmap::engine::perception {
namespace {

using core::show;

void check_range(const std::string& name, double value, double lo, double hi, bool open_lo = false) {
  core::check_range("screen detector", name, value, lo, hi,
                    open_lo ? core::LowerBound::open : core::LowerBound::closed);
}

std::string describe(const ScreenRegion& r) {
  return "x " + std::to_string(r.x) + ", y " + std::to_string(r.y) + ", " + std::to_string(r.width) + "x" +
         std::to_string(r.height);
}

ScreenRegion region_from_json(const nlohmann::json& json) {
  if (json.is_string()) {
    if (json.get<std::string>() != "auto") {
      throw Error("screen detector option region must be \"auto\" or {x, y, width, height}, got \"" +
                  json.get<std::string>() + "\"");
    }
    return {};
  }
  if (!json.is_object()) throw Error("screen detector option region must be \"auto\" or an object {x, y, width, height}");
  ScreenRegion r;
  constexpr long long kMaxPixels = 1 << 20;
  core::read_options(json, "screen detector",
                     {{"x", core::OptionField::Integer{&r.x, 0, kMaxPixels}},
                      {"y", core::OptionField::Integer{&r.y, 0, kMaxPixels}},
                      {"width", core::OptionField::Integer{&r.width, 0, kMaxPixels}},
                      {"height", core::OptionField::Integer{&r.height, 0, kMaxPixels}}},
                     {}, "region.");
  return r;
}

ScreenLocatorOptions locator_from_json(const nlohmann::json& json) {
  ScreenLocatorOptions o;
  core::read_options(json, "screen detector",
                     {{"min_area", core::OptionField::Integer{&o.min_area, 16, 100000}},
                      {"min_quad_fill", &o.min_quad_fill},
                      {"max_aspect", &o.max_aspect},
                      {"bezel_width", &o.bezel_width},
                      {"bezel_max_value", &o.bezel_max_value},
                      {"min_bezel_fraction", &o.min_bezel_fraction},
                      {"within_workspace", &o.within_workspace}},
                     {}, "locate.");
  return o;
}

}  // namespace

void ScreenLocatorOptions::validate() const {
  check_range("locate.min_area", min_area, 16, 100000);
  check_range("locate.min_quad_fill", min_quad_fill, 0, 1, true);
  check_range("locate.max_aspect", max_aspect, 1, 50);
  check_range("locate.bezel_width", bezel_width, 0, 1, true);
  check_range("locate.bezel_max_value", bezel_max_value, 0, 1);
  check_range("locate.min_bezel_fraction", min_bezel_fraction, 0, 1);
}

void ScreenOptions::validate() const {
  if (region.is_set() && (region.width <= 0 || region.height <= 0 || region.x < 0 || region.y < 0)) {
    throw Error("screen detector option region must have x, y >= 0 and a positive size, got " +
                describe(region));
  }
  check_range("min_saturation", min_saturation, 0, 1);
  check_range("min_value", min_value, 0, 1);
  check_range("red_hue_tolerance", red_hue_tolerance, 1, 60);
  check_range("green_hue_tolerance", green_hue_tolerance, 1, 60);
  check_range("min_fraction", min_fraction, 0, 1, true);
  check_range("dominance", dominance, 1, 100);
  check_range("wait_seconds", wait_seconds, 0, 600);
  check_range("wait_step_seconds", wait_step_seconds, 0.05, 60);
  if (median_aperture != 1 && median_aperture != 3 && median_aperture != 5 && median_aperture != 7) {
    throw Error("screen detector option median_aperture must be 1, 3, 5 or 7, got " +
                std::to_string(median_aperture));
  }
  locate.validate();
}

nlohmann::json to_json(const ScreenOptions& o) {
  const ScreenRegion& r = o.region;
  const ScreenLocatorOptions& l = o.locate;
  return {{"region", r.is_set() ? nlohmann::json{{"x", core::as_written(r.x)}, {"y", core::as_written(r.y)}, {"width", core::as_written(r.width)}, {"height", core::as_written(r.height)}}
                                : nlohmann::json("auto")},
          {"min_saturation", core::as_written(o.min_saturation)},
          {"min_value", core::as_written(o.min_value)},
          {"red_hue_tolerance", core::as_written(o.red_hue_tolerance)},
          {"green_hue_tolerance", core::as_written(o.green_hue_tolerance)},
          {"min_fraction", core::as_written(o.min_fraction)},
          {"dominance", core::as_written(o.dominance)},
          {"median_aperture", core::as_written(o.median_aperture)},
          {"wait_seconds", core::as_written(o.wait_seconds)},
          {"wait_step_seconds", core::as_written(o.wait_step_seconds)},
          {"locate",
           {{"min_area", core::as_written(l.min_area)},
            {"min_quad_fill", core::as_written(l.min_quad_fill)},
            {"max_aspect", core::as_written(l.max_aspect)},
            {"bezel_width", core::as_written(l.bezel_width)},
            {"bezel_max_value", core::as_written(l.bezel_max_value)},
            {"min_bezel_fraction", core::as_written(l.min_bezel_fraction)},
            {"within_workspace", core::as_written(l.within_workspace)}}}};
}

ScreenOptions screen_options_from_json(const nlohmann::json& json) {
  ScreenOptions o;
  const auto other = [&o](const std::string& key, const nlohmann::json& value) {
    if (key == "region") {
      o.region = region_from_json(value);
    } else if (key == "locate") {
      o.locate = locator_from_json(value);
    } else {
      return false;
    }
    return true;
  };
  core::read_options(json, "screen detector",
                     {{"min_saturation", &o.min_saturation},
                      {"min_value", &o.min_value},
                      {"red_hue_tolerance", &o.red_hue_tolerance},
                      {"green_hue_tolerance", &o.green_hue_tolerance},
                      {"min_fraction", &o.min_fraction},
                      {"dominance", &o.dominance},
                      {"median_aperture", core::OptionField::Integer{&o.median_aperture, -1, 99}},
                      {"wait_seconds", &o.wait_seconds},
                      {"wait_step_seconds", &o.wait_step_seconds}},
                     other, "",
                     "region, min_saturation, min_value, red_hue_tolerance, green_hue_tolerance, min_fraction, "
                     "dominance, median_aperture, wait_seconds, wait_step_seconds, locate");
  o.validate();
  return o;
}

}  // namespace affmap::engine::perception
