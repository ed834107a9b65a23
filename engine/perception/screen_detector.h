#pragma once
/// @file
/// The screen-colour detector (DESIGN.md step 7): the state of a button
/// panel's status rectangle in the camera's RGB image.
///
/// The region is median-filtered (salt-and-pepper and sensor noise), turned
/// to HSV, and each pixel counted as red or green when it is saturated and
/// bright enough and its hue is in the colour's band. Hue and saturation do
/// not change when the whole image is brighter or dimmer, so the decision is
/// robust to exposure; only very dark pixels (value under min_value) are
/// ignored, as their hue is noise.

#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "engine/core/image.h"

namespace affmap::engine::perception {

/// A pixel rectangle: x, y of the top-left corner, width × height.
struct ScreenRegion {
  int x = 0, y = 0, width = 0, height = 0;
};

struct ScreenOptions {
  /// Where the status rectangle is in the image (from the config). The
  /// default, all zeros, means "not configured": it validates, but
  /// read_screen() refuses it.
  ScreenRegion region;
  /// A pixel is coloured when its HSV saturation and value (both in [0, 1])
  /// reach these. Ranges [0, 1].
  float min_saturation = 0.35f;
  float min_value = 0.08f;
  /// Hue bands in degrees: red within red_hue_tolerance of 0°, green within
  /// green_hue_tolerance of 120°. Ranges [1, 60].
  float red_hue_tolerance = 25.0f;
  float green_hue_tolerance = 35.0f;
  /// The state is a colour when that colour's pixels are at least this
  /// fraction of the region and at least `dominance` times the other
  /// colour's. Ranges (0, 1] and [1, 100].
  float min_fraction = 0.25f;
  float dominance = 3.0f;
  /// Median filter aperture (odd, 1 = off). Range {1, 3, 5, 7}.
  int median_aperture = 5;

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
};

/// {"region": {"x","y","width","height"}, "min_saturation", ...}
nlohmann::json to_json(const ScreenOptions& options);
/// @throw affmap::Error on an unknown key, a wrong type or a bad value, naming the key
ScreenOptions screen_options_from_json(const nlohmann::json& json);

enum class ScreenState { unknown, red, green };
/// "unknown" / "red" / "green".
std::string_view to_string(ScreenState state);

struct ScreenReading {
  ScreenState state = ScreenState::unknown;
  /// Fractions of the region's pixels counted red and green.
  float red = 0, green = 0;
};

/// @throw affmap::Error when the options are invalid, the region is not set,
///        the image is empty or the region is not inside the image (naming both)
ScreenReading read_screen(const core::Image& image, const ScreenOptions& options);

}  // namespace affmap::engine::perception
