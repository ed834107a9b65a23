#include "engine/perception/internal/lab_bins.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "engine/perception/lab.h"

namespace affmap::engine::perception::internal {
namespace {

constexpr int kBins = 5;
/// A value this close to an inner bin edge (in bin widths) is binned exactly.
constexpr float kMargin = 1e-3f;

/// floor(kBins · (value − lo) / (hi − lo)) in float, clamped: the features' binning.
int bin_of(float value, float lo, float hi) {
  const int bin = static_cast<int>(std::floor((value - lo) / (hi - lo) * kBins));
  return std::clamp(bin, 0, kBins - 1);
}

/// The inverse sRGB transfer function of each 8-bit value, and the cube
/// roots of the centres of 256 mantissa intervals for each exponent residue
/// modulo 3 (t = m·2^(3q + r), m ∈ [1, 2), r ∈ {0, 1, 2}), in float.
struct Tables {
  std::array<float, 256> linear{};
  std::array<float, 3 * 256> cube_root{};

  Tables() {
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      linear[static_cast<std::size_t>(i)] = static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 256; ++k) {
        cube_root[static_cast<std::size_t>(r * 256 + k)] = static_cast<float>(std::cbrt((1.0 + (k + 0.5) / 256.0) * (1 << r)));
      }
    }
  }
};

/// t^(1/3) for a normal positive t: the table's value (within 7·10⁻⁴), then
/// one Newton step (within 10⁻⁶).
float cube_root(const Tables& tables, float t) {
  std::uint32_t bits;
  std::memcpy(&bits, &t, sizeof bits);
  const int e = static_cast<int>(bits >> 23) - 127;
  const int q = (e + 300) / 3 - 100;  // ⌊e/3⌋ for e ≥ −300
  const int r = e - 3 * q;
  const std::uint32_t scale_bits = static_cast<std::uint32_t>(q + 127) << 23;
  float scale;
  std::memcpy(&scale, &scale_bits, sizeof scale);
  const float y = tables.cube_root[static_cast<std::size_t>(r * 256) + ((bits >> 15) & 0xFFu)] * scale;
  return y - (y * y * y - t) / (3.0f * y * y);
}

/// The CIE law: the cube root above (6/29)³, its linear part below.
float lab_f(const Tables& tables, float t) {
  constexpr float kDelta3 = 216.0f / 24389.0f;  // (6/29)³
  return t > kDelta3 ? cube_root(tables, t) : t * (841.0f / 108.0f) + 4.0f / 29.0f;
}

/// The bin of value and whether it is safely away from the inner edges.
/// Values lie within [−2, 2] of the range, so t + 16 is positive and its
/// truncation a floor.
bool safe_bin(float value, float lo, float hi, std::uint32_t& bin) {
  const float t = (value - lo) * (kBins / (hi - lo));
  const int nearest = static_cast<int>(t + 16.5f) - 16;
  bin = static_cast<std::uint32_t>(std::clamp(static_cast<int>(t + 16.0f) - 16, 0, kBins - 1));
  return !(std::fabs(t - static_cast<float>(nearest)) < kMargin && nearest >= 1 && nearest <= kBins - 1);
}

}  // namespace

std::uint32_t exact_lab_bins(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  const Lab lab = srgb_to_lab(r, g, b);
  return static_cast<std::uint32_t>(bin_of(lab.l, 0.0f, 100.0f) | bin_of(lab.a, -128.0f, 127.0f) << 8 |
                                    bin_of(lab.b, -128.0f, 127.0f) << 16);
}

std::uint32_t lab_bins(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  static const Tables tables;
  const float R = tables.linear[r], G = tables.linear[g], B = tables.linear[b];
  // x / 0.95047 and z / 1.08883: the white point folded into the matrix.
  const float x = (0.4124564f / 0.95047f) * R + (0.3575761f / 0.95047f) * G + (0.1804375f / 0.95047f) * B;
  const float y = 0.2126729f * R + 0.7151522f * G + 0.0721750f * B;
  const float z = (0.0193339f / 1.08883f) * R + (0.1191920f / 1.08883f) * G + (0.9503041f / 1.08883f) * B;
  const float fx = lab_f(tables, x), fy = lab_f(tables, y), fz = lab_f(tables, z);
  std::uint32_t l = 0, a = 0, bb = 0;
  const bool safe = safe_bin(116.0f * fy - 16.0f, 0.0f, 100.0f, l) & safe_bin(500.0f * (fx - fy), -128.0f, 127.0f, a) &
                    safe_bin(200.0f * (fy - fz), -128.0f, 127.0f, bb);
  return safe ? l | a << 8 | bb << 16 : exact_lab_bins(r, g, b);
}

}  // namespace affmap::engine::perception::internal
