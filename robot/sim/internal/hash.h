#pragma once
/// @file
/// Counter-based random numbers for the simulator: a value is a pure function
/// of (seed, frame, pixel, stream), so a frame can be regenerated exactly and
/// pixels can be drawn in any order. splitmix64 finaliser (Steele et al.).

#include <cmath>
#include <cstdint>

namespace affmap::robot::sim::internal {

inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// 64 random bits for one (seed, a, b) triple.
inline std::uint64_t hash3(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  return mix64(seed ^ mix64(a ^ mix64(b)));
}

/// Uniform in [0, 1) from the top 24 bits.
inline float unit_from(std::uint64_t bits) {
  return static_cast<float>(bits >> 40) * (1.0f / 16777216.0f);
}

/// Approximately standard normal from 64 bits: the Irwin-Hall sum of four
/// 16-bit uniforms, centred and scaled to unit variance (bounded at ±3.46σ;
/// a 5 ns draw instead of Box-Muller's ~20 ns, which matters at 217k pixels).
inline float normal_from(std::uint64_t bits) {
  const float s = static_cast<float>(bits & 0xffffu) + static_cast<float>((bits >> 16) & 0xffffu) +
                  static_cast<float>((bits >> 32) & 0xffffu) + static_cast<float>(bits >> 48);
  return (s * (1.0f / 65536.0f) - 2.0f) * 1.7320508f;
}

/// floor() for |x| < 2^31 without a libm call (baseline x86-64 has no
/// SSE4.1 round instruction, and this runs several times per pixel).
inline float fast_floor(float x) {
  const float t = static_cast<float>(static_cast<std::int32_t>(x));
  return t > x ? t - 1.0f : t;
}

/// A small sequential generator for the physics (drops, resets), seeded.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : state_(seed) {}
  std::uint64_t next() { return mix64(state_++); }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
  }
  /// Standard normal (Box-Muller; exact, used rarely).
  double normal() {
    const double u1 = uniform(1e-12, 1.0);
    const double u2 = uniform(0.0, 1.0);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  std::uint64_t state() const { return state_; }

 private:
  std::uint64_t state_;
};

}  // namespace affmap::robot::sim::internal
