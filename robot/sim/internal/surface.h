#pragma once
/// @file
/// Colour of a surface point as the camera sees it: the part's colour,
/// modulated by its texture and a soft overhead light.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "robot/sim/internal/hash.h"
#include "robot/sim/scene_object.h"

namespace affmap::robot::sim::internal {

/// Periodic triangle wave of period 1, range [-1, 1].
inline float triangle(float x) {
  const float f = x - fast_floor(x);
  return 4.0f * std::abs(f - 0.5f) - 1.0f;
}

/// Multiplicative texture factor at a point of the part (its local frame,
/// so the pattern moves with the object).
inline float texture_factor(Texture texture, const Eigen::Vector3f& p) {
  switch (texture) {
    case Texture::none: return 1.0f;
    case Texture::wood: {
      // Rings across local x, wavy along y and z; a triangle wave is enough.
      const float wave = 0.25f * triangle(3.0f * p.y() + 2.0f * p.z());
      return 1.0f + 0.10f * triangle(30.0f * p.x() + wave);
    }
    case Texture::speckle: {
      const auto cell = [](float v) {
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(fast_floor(v * 250.0f)));
      };
      const std::uint64_t h = hash3(cell(p.x()), cell(p.y()), cell(p.z()));
      return 0.92f + 0.16f * unit_from(h);
    }
  }
  return 1.0f;
}

/// Lambert shading with a light above and in front of the table, plus
/// ambient: 0.72 .. 1.0.
inline float shade(const Eigen::Vector3f& world_normal) {
  static const Eigen::Vector3f light = Eigen::Vector3f(-0.35f, 0.15f, 1.0f).normalized();
  return 0.72f + 0.28f * std::max(0.0f, world_normal.dot(light));
}

}  // namespace affmap::robot::sim::internal
