#pragma once
/// @file
/// The scene generator's random draws, all through one seeded Rng (hash.h),
/// so that a scene is a pure function of its family and seed.

#include <cstdint>
#include <vector>

#include "engine/core/image.h"
#include "robot/sim/internal/hash.h"

namespace affmap::robot::sim::internal {

/// Uniform float in [lo, hi).
inline float uniform(Rng& rng, double lo, double hi) { return static_cast<float>(rng.uniform(lo, hi)); }

/// Uniform integer in [lo, hi] (inclusive; the modulo bias is below 1e-15).
inline int integer(Rng& rng, int lo, int hi) {
  return lo + static_cast<int>(rng.next() % static_cast<std::uint64_t>(hi - lo + 1));
}

/// True with probability p.
inline bool chance(Rng& rng, double p) { return rng.uniform(0.0, 1.0) < p; }

/// An index drawn with probability proportional to its weight (weights ≥ 0,
/// not all zero).
inline std::size_t weighted(Rng& rng, const std::vector<double>& weights) {
  double total = 0.0;
  for (double w : weights) total += w;
  double at = rng.uniform(0.0, total);
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (at < weights[i]) return i;
    at -= weights[i];
  }
  return weights.size() - 1;
}

/// One element of a non-empty list, uniformly.
template <typename T>
const T& one_of(Rng& rng, const std::vector<T>& items) {
  return items[static_cast<std::size_t>(integer(rng, 0, static_cast<int>(items.size()) - 1))];
}

/// A colour moved by up to ±amount on each channel (clamped to [0, 255]).
inline core::Rgb jitter(Rng& rng, core::Rgb c, int amount) {
  const auto move = [&](std::uint8_t v) {
    const int moved = static_cast<int>(v) + integer(rng, -amount, amount);
    return static_cast<std::uint8_t>(moved < 0 ? 0 : (moved > 255 ? 255 : moved));
  };
  const std::uint8_t r = move(c.r), g = move(c.g), b = move(c.b);
  return {r, g, b};
}

}  // namespace affmap::robot::sim::internal
