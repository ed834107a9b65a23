#include "engine/perception/lab.h"

#include <array>
#include <cmath>

namespace affmap::engine::perception {
namespace {

/// Inverse sRGB transfer function of each 8-bit value.
const std::array<double, 256>& linear_table() {
  static const std::array<double, 256> table = [] {
    std::array<double, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      t[static_cast<std::size_t>(i)] =
          c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
    }
    return t;
  }();
  return table;
}

double lab_f(double t) {
  constexpr double delta = 6.0 / 29.0;
  return t > delta * delta * delta ? std::cbrt(t) : t / (3.0 * delta * delta) + 4.0 / 29.0;
}

}  // namespace

Lab srgb_to_lab(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  const auto& lin = linear_table();
  const double R = lin[r], G = lin[g], B = lin[b];
  const double x = 0.4124564 * R + 0.3575761 * G + 0.1804375 * B;
  const double y = 0.2126729 * R + 0.7151522 * G + 0.0721750 * B;
  const double z = 0.0193339 * R + 0.1191920 * G + 0.9503041 * B;
  const double fx = lab_f(x / 0.95047), fy = lab_f(y / 1.0), fz = lab_f(z / 1.08883);
  Lab lab;
  lab.l = static_cast<float>(116.0 * fy - 16.0);
  lab.a = static_cast<float>(500.0 * (fx - fy));
  lab.b = static_cast<float>(200.0 * (fy - fz));
  return lab;
}

}  // namespace affmap::engine::perception
