#pragma once
/// @file
/// The Kinect v2 noise model of KinectNoise, per pixel, with its constants
/// precomputed once per frame. Draws come from the pixel's hashes (hash.h),
/// so a pixel's noise does not depend on the order pixels are visited.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "engine/core/image.h"
#include "robot/sim/internal/hash.h"
#include "robot/sim/kinect_options.h"

namespace affmap::robot::sim::internal {

/// Uniform in [0, 1) from the low 16 bits.
inline float unit16(std::uint64_t bits) { return static_cast<float>(bits & 0xffffu) * (1.0f / 65536.0f); }

/// Unit-variance triangular draw from the low 20 bits.
inline float triangular_from(std::uint64_t bits) {
  const float u1 = static_cast<float>(bits & 0x3ffu) * (1.0f / 1024.0f);
  const float u2 = static_cast<float>((bits >> 10) & 0x3ffu) * (1.0f / 1024.0f);
  return (u1 + u2 - 1.0f) * 2.4494897f;
}

inline std::uint8_t to_byte(float v) {
  return static_cast<std::uint8_t>(std::clamp(static_cast<int>(v + 0.5f), 0, 255));
}

class PixelNoise {
 public:
  explicit PixelNoise(const KinectNoise& n)
      : min_range_(static_cast<float>(n.min_range)),
        max_range_(static_cast<float>(n.max_range)),
        cos_start_(std::cos(static_cast<float>(n.grazing_start_deg) * kRadian)),
        graze_scale_(1.0f / (cos_start_ - std::cos(static_cast<float>(n.grazing_end_deg) * kRadian))),
        dark_(static_cast<float>(n.dark_luminance)),
        inv_dark_(dark_ > 0.0f ? 1.0f / dark_ : 0.0f),
        edge_jump_(static_cast<float>(n.edge_jump)),
        flying_(static_cast<float>(n.flying_probability)),
        sigma_(static_cast<float>(n.depth_sigma_at_1m)),
        step_(static_cast<float>(n.quantisation)),
        inv_step_(step_ > 0.0f ? 1.0f / step_ : 0.0f),
        colour_sigma_(static_cast<float>(n.colour_sigma)) {}

  float max_range() const { return max_range_; }

  /// The observed colour of a surface of colour `base` lit by `light`.
  /// @param bits 60 random bits (20 per channel)
  core::Rgb colour(core::Rgb base, float light, std::uint64_t bits) const {
    return {to_byte(base.r * light + colour_sigma_ * triangular_from(bits)),
            to_byte(base.g * light + colour_sigma_ * triangular_from(bits >> 20)),
            to_byte(base.b * light + colour_sigma_ * triangular_from(bits >> 40))};
  }

  /// Whether the return is missing: out of range, grazing (cos of the
  /// incidence angle), dark (luminance 0..1). `bits`: bits 0–31 are used.
  bool missing(float z, float cos_incidence, float luminance, std::uint64_t bits) const {
    if (z < min_range_ || z > max_range_) return true;
    const float p_graze = std::clamp((cos_start_ - cos_incidence) * graze_scale_, 0.0f, 1.0f);
    if (unit16(bits) < p_graze) return true;
    return luminance < dark_ && unit16(bits >> 16) < 1.0f - luminance * inv_dark_;
  }

  /// The measured depth: flying pixel toward `partner` (the neighbour's
  /// depth across a jump of `jump` metres), Gaussian noise, quantisation.
  /// `bits`: bits 32–63 are used; `noise_bits`: 64 bits.
  float depth(float z, float partner, float jump, std::uint64_t bits, std::uint64_t noise_bits) const {
    if (jump > edge_jump_ && unit16(bits >> 32) < flying_) z += unit16(bits >> 48) * (partner - z);
    z += sigma_ * z * z * normal_from(noise_bits);
    if (step_ > 0.0f) z = fast_floor(z * inv_step_ + 0.5f) * step_;
    return z;
  }

 private:
  static constexpr float kRadian = 3.14159265358979f / 180.0f;
  float min_range_, max_range_, cos_start_, graze_scale_, dark_, inv_dark_, edge_jump_, flying_;
  float sigma_, step_, inv_step_, colour_sigma_;
};

}  // namespace affmap::robot::sim::internal
