#pragma once
/// @file
/// The feature's Lab histogram bins of a colour (features.h: 5 bins each of
/// L* over [0, 100], a* and b* over [−128, 127], end bins open), exactly as
/// binning srgb_to_lab() gives them, without its three double cube roots on
/// almost every colour.
///
/// A float approximation of the same conversion (a tabled float cube root
/// and one Newton step: < 10⁻⁶ relative, so L*, a* and b* within 10⁻³ of the
/// exact values) decides every bin whose value lies more than 0.01 bin widths
/// from an inner bin edge; a colour with a value closer than that goes to
/// srgb_to_lab() itself.

#include <cstdint>

namespace affmap::engine::perception::internal {

/// L*, a*, b* bins (0–4 each) of an 8-bit sRGB colour, packed
/// L | a << 8 | b << 16 (one register, no bytes to reassemble).
std::uint32_t lab_bins(std::uint8_t r, std::uint8_t g, std::uint8_t b);

/// The same through srgb_to_lab() (the reference lab_bins() is tested against).
std::uint32_t exact_lab_bins(std::uint8_t r, std::uint8_t g, std::uint8_t b);

}  // namespace affmap::engine::perception::internal
