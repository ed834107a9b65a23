#pragma once
/// @file
/// sRGB → CIE L*a*b* conversion (D65 white, 2° observer), as used by the
/// colour part of the supervoxel feature.

#include <cstdint>

namespace affmap::engine::perception {

/// CIE L*a*b*: L in [0, 100], a and b roughly in [−128, 127].
struct Lab {
  float l = 0, a = 0, b = 0;
};

/// Converts an 8-bit sRGB colour: the sRGB transfer function is inverted
/// (the 0.04045 linear segment, then ((c + 0.055) / 1.055)^2.4), the linear
/// values go to XYZ with the IEC 61966-2-1 matrix, then to Lab relative to the
/// D65 white (0.95047, 1, 1.08883) with the CIE cube-root law and its linear
/// part below (6/29)^3. Examples: white → (100, 0, 0); pure red →
/// (53.24, 80.09, 67.20).
Lab srgb_to_lab(std::uint8_t r, std::uint8_t g, std::uint8_t b);

}  // namespace affmap::engine::perception
