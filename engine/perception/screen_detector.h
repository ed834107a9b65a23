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
///
/// Where the rectangle is comes from the config (`region`) or, when that is
/// not set, from locate_screen() (screen_locator.h) on each image.

#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "engine/core/image.h"

namespace affmap::engine::perception {

/// A pixel rectangle: x, y of the top-left corner, width × height.
struct ScreenRegion {
  int x = 0, y = 0, width = 0, height = 0;

  /// All zeros means "not configured" (JSON "auto": locate the display).
  bool is_set() const { return x != 0 || y != 0 || width != 0 || height != 0; }
};

/// How locate_screen() tells the status display from other red or green
/// things (screen_locator.h explains the rule).
struct ScreenLocatorOptions {
  /// Smallest display, pixels of its colour. Range [16, 100000].
  int min_area = 300;
  /// Intersection over union of the region's pixels and the quadrilateral
  /// fitted to its outline: 1 for a rectangle seen in any perspective,
  /// 0.64 for a disc. Range (0, 1].
  float min_quad_fill = 0.85f;
  /// Longest / shortest side of the region's minimum-area rectangle.
  /// Range [1, 50].
  float max_aspect = 4.0f;
  /// The bezel: a ring around the quadrilateral, `bezel_width` × its shorter
  /// side wide (at least 2 pixels), of which at least `min_bezel_fraction`
  /// must be dark (HSV value ≤ bezel_max_value). min_bezel_fraction 0
  /// disables the test. Ranges (0, 1], [0, 1], [0, 1].
  float bezel_width = 0.15f;
  float bezel_max_value = 0.3f;
  float min_bezel_fraction = 0.6f;
  /// Only pixels whose registered cloud point is inside the run's workspace
  /// count (the cloud has the image's width × height).
  bool within_workspace = false;

  /// @throw affmap::Error naming the field (locate.<key>) and value when out of range
  void validate() const;
};

struct ScreenOptions {
  /// Where the status rectangle is in the image (from the config). The
  /// default, all zeros, means "not configured": it validates, the effect
  /// detector then locates the display, and read_screen() refuses it.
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
  /// The locator's rule, used when `region` is not set.
  ScreenLocatorOptions locate;
  /// A press is read as red turning green, so a screen still green from the
  /// last press (it stays so for a while) must turn red first: the robot
  /// looks again every `wait_step_seconds` for at most `wait_seconds` before
  /// it presses (then the press is undecided). 0 never waits. Ranges
  /// [0, 600] and [0.05, 60].
  float wait_seconds = 10.0f;
  float wait_step_seconds = 1.0f;

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
};

/// {"region": {"x","y","width","height"} or "auto", "min_saturation", ...,
///  "locate": {"min_area", ...}}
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
