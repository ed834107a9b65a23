#include "engine/perception/internal/pair_bins.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>

#include <pcl/features/pfh_tools.h>

#include "engine/core/target_clones.h"

#if __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "pair_bins packs PairBin's bytes little-endian"
#endif

namespace affmap::engine::perception::internal {
namespace {

constexpr int kBins = 11;
constexpr float kPi = static_cast<float>(M_PI);
/// |t − nearest integer| below this (t = θ's bin coordinate in [0, 11]) goes
/// to PCL: ~5.7e-4 rad, hundreds of times the polynomial's error (< 1e-6 rad).
constexpr float kEdgeMargin = 1e-3f;
/// ||n₁·d| − |n₂·d|| below this goes to PCL. acos has slope ≤ −1, so a larger
/// gap orders acosf's results (≤ 1 ulp ≈ 1.2e-7 off) the same way.
constexpr float kTieMargin = 1e-5f;
/// |n·d| above this goes to PCL (acosf(> 1) is NaN, which never swaps).
constexpr float kUnitMargin = 1.0f - 1e-4f;

/// The binning of local_fpfh, in float.
int bin_of(float value, float lo, float hi) {
  const int b = static_cast<int>(std::floor(kBins * ((value - lo) / (hi - lo))));
  return std::clamp(b, 0, kBins - 1);
}

/// Eigen's Vector4f dot product with the 4th lanes 0, as PCL's library computes it.
inline float dot(float ax, float ay, float az, float bx, float by, float bz) {
  return (ax * bx + az * bz) + (ay * by + 0.0f);
}

/// atan2 to ~1e-7 rad (Cephes' atanf polynomial on [0, tan π/8] after
/// reduction), branch-free so that it vectorises.
inline float fast_atan2(float y, float x) {
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  // Divisions unconditional, selects after: a branch-free loop body.
  const float q = lo / hi;
  const float a = hi > 0.0f ? q : 0.0f;
  const bool reduce = a > 0.41421356f;
  const float reduced = (a - 1.0f) / (a + 1.0f);
  const float r = reduce ? reduced : a;
  const float z = r * r;
  float t = (((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z - 3.33329491539e-1f) * z * r + r;
  t = reduce ? t + 0.25f * kPi : t;
  t = ay > ax ? 0.5f * kPi - t : t;
  t = x < 0.0f ? kPi - t : t;
  return y < 0.0f ? -t : t;
}

/// A code no valid PairBin has (its valid byte is 0 or 1).
constexpr std::uint32_t kExactCode = 0xFFFFFFFFu;

/// The vectorisable part: every float below is computed as PCL computes it,
/// except θ (its bin is kept only away from the edges). Flags are combined
/// with & and | so that the loop has no branch.
AFFMAP_TARGET_CLONES
void kernel(const float* __restrict p1, const float* __restrict n1, const float* __restrict x,
            const float* __restrict y, const float* __restrict z, const float* __restrict nx,
            const float* __restrict ny, const float* __restrict nz, std::size_t m,
            std::uint32_t* __restrict code) {
  const float px = p1[0], py = p1[1], pz = p1[2], n1x = n1[0], n1y = n1[1], n1z = n1[2];
  for (std::size_t k = 0; k < m; ++k) {
    const float dx = x[k] - px, dy = y[k] - py, dz = z[k] - pz;
    const float f4 = std::sqrt(dot(dx, dy, dz, dx, dy, dz));
    const float a1 = dot(n1x, n1y, n1z, dx, dy, dz) / f4;
    const float a2 = dot(nx[k], ny[k], nz[k], dx, dy, dz) / f4;
    const float m1 = std::fabs(a1), m2 = std::fabs(a2);
    const bool swap = m1 < m2;  // acos|a1| > acos|a2|
    const bool risky = (std::fabs(m1 - m2) < kTieMargin) | (m1 > kUnitMargin) | (m2 > kUnitMargin);
    const float ux = swap ? nx[k] : n1x, uy = swap ? ny[k] : n1y, uz = swap ? nz[k] : n1z;
    const float qx = swap ? n1x : nx[k], qy = swap ? n1y : ny[k], qz = swap ? n1z : nz[k];
    const float ex = swap ? -dx : dx, ey = swap ? -dy : dy, ez = swap ? -dz : dz;
    const float phi = swap ? -a2 : a1;
    float vx = ey * uz - ez * uy, vy = ez * ux - ex * uz, vz = ex * uy - ey * ux;
    const float vn = std::sqrt(dot(vx, vy, vz, vx, vy, vz));
    vx /= vn, vy /= vn, vz /= vn;
    const float wx = uy * vz - uz * vy, wy = uz * vx - ux * vz, wz = ux * vy - uy * vx;
    const float alpha = dot(vx, vy, vz, qx, qy, qz);
    const float theta = fast_atan2(dot(wx, wy, wz, qx, qy, qz), dot(ux, uy, uz, qx, qy, qz));
    const float t = kBins * ((theta + kPi) / (2.0f * kPi));
    const float ta = kBins * ((alpha + 1.0f) / 2.0f), tp = kBins * ((phi + 1.0f) / 2.0f);
    const bool edge = !(std::fabs(t - std::floor(t + 0.5f)) >= kEdgeMargin);  // NaN: edge
    const bool finite = (ta == ta) & (tp == tp);
    const bool invalid = (f4 == 0.0f) | (!risky & (vn == 0.0f));
    const bool ok = !invalid & !risky & !edge & finite;
    const std::int32_t bt = std::clamp(static_cast<std::int32_t>(ok ? t : 0.0f), 0, kBins - 1);
    const std::int32_t ba = std::clamp(static_cast<std::int32_t>(std::floor(ok ? ta : 0.0f)), 0, kBins - 1);
    const std::int32_t bp = std::clamp(static_cast<std::int32_t>(std::floor(ok ? tp : 0.0f)), 0, kBins - 1);
    // PairBin's bytes (theta, alpha, phi, valid), little-endian; kExactCode: ask PCL.
    const std::uint32_t packed = static_cast<std::uint32_t>(bt | ba << 8 | bp << 16 | 1 << 24);
    code[k] = invalid ? 0u : ok ? packed : kExactCode;
  }
}

}  // namespace

float approx_atan2(float y, float x) { return fast_atan2(y, x); }

void PairCandidates::reserve_more(std::size_t count) {
  const std::size_t want = n_ + count;
  if (want <= x.size()) return;
  const std::size_t grown = std::max(want, 2 * x.size());
  for (auto* v : {&x, &y, &z, &nx, &ny, &nz}) v->resize(grown);
}

PairBin exact_pair_bin(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const Eigen::Vector3f& p2,
                       const Eigen::Vector3f& n2) {
  float f1, f2, f3, f4;
  PairBin out;
  out.valid = pcl::computePairFeatures(Eigen::Vector4f(p1.x(), p1.y(), p1.z(), 0.0f),
                                       Eigen::Vector4f(n1.x(), n1.y(), n1.z(), 0.0f),
                                       Eigen::Vector4f(p2.x(), p2.y(), p2.z(), 0.0f),
                                       Eigen::Vector4f(n2.x(), n2.y(), n2.z(), 0.0f), f1, f2, f3, f4);
  if (!out.valid) return out;
  out.theta = static_cast<std::uint8_t>(bin_of(f1, -kPi, kPi));
  out.alpha = static_cast<std::uint8_t>(bin_of(f2, -1.0f, 1.0f));
  out.phi = static_cast<std::uint8_t>(bin_of(f3, -1.0f, 1.0f));
  return out;
}

void pair_bins(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const PairCandidates& c,
               std::vector<PairBin>& out) {
  static_assert(sizeof(PairBin) == 4 && offsetof(PairBin, valid) == 3, "PairBin is the kernel's 4 bytes");
  const std::size_t m = c.size();
  thread_local std::vector<std::uint32_t> codes;
  if (codes.size() < m) codes.resize(m);
  kernel(p1.data(), n1.data(), c.x.data(), c.y.data(), c.z.data(), c.nx.data(), c.ny.data(), c.nz.data(), m,
         codes.data());
  out.resize(m);
  std::memcpy(static_cast<void*>(out.data()), codes.data(), m * sizeof(std::uint32_t));
  for (std::size_t k = 0; k < m; ++k) {
    if (codes[k] != kExactCode) continue;
    out[k] = exact_pair_bin(p1, n1, Eigen::Vector3f(c.x[k], c.y[k], c.z[k]),
                            Eigen::Vector3f(c.nx[k], c.ny[k], c.nz[k]));
  }
}

}  // namespace affmap::engine::perception::internal
