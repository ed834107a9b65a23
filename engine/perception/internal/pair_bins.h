#pragma once
/// @file
/// The SPFH bins of PCL's point-pair features, without the trigonometry.
///
/// pcl::computePairFeatures(p1, n1, p2, n2) returns θ = atan2(w·n₂, u·n₂),
/// α = v·n₂ and φ = u·(p₂−p₁)/‖p₂−p₁‖ after choosing which end is the source
/// by comparing acos|n₁·d| with acos|n₂·d|; FPFH only needs the bin of each of
/// them (11 bins over [−π, π], [−1, 1], [−1, 1]). pair_bins() computes α and φ
/// with the same float operations in the same order as PCL's compiled code
/// (Eigen's 4-lane dot products: (x₀ + x₂) + (x₁ + 0)), replaces the acos
/// comparison by the equivalent |n₁·d| < |n₂·d| and atan2 by a polynomial,
/// and hands every pair where that could change a bin (a near tie of the two
/// angles, θ within 10⁻³ bin of a bin edge, |n·d| near 1, a degenerate
/// frame) to PCL's own function. The bins are therefore exactly PCL's.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace affmap::engine::perception::internal {

/// Bins of one pair; valid = false where PCL's computePairFeatures returns
/// false (coincident points, or the normal parallel to p₂ − p₁), which FPFH
/// counts as a neighbour without adding to any bin.
struct PairBin {
  std::uint8_t theta = 0, alpha = 0, phi = 0;
  bool valid = false;
};

/// The other ends of the pairs of one voxel, structure of arrays: the first
/// size() entries of each array are the candidates (the arrays keep their
/// storage across clear(), so filling them does not allocate).
struct PairCandidates {
  std::vector<float> x, y, z, nx, ny, nz;
  void clear() { n_ = 0; }
  /// Makes room for `count` more candidates without allocating in push().
  void reserve_more(std::size_t count);
  void push(float px, float py, float pz, const Eigen::Vector3f& n) { push(px, py, pz, n.x(), n.y(), n.z()); }
  void push(float px, float py, float pz, float nx_, float ny_, float nz_) {
    if (n_ == x.size()) reserve_more(1);
    x[n_] = px, y[n_] = py, z[n_] = pz;
    nx[n_] = nx_, ny[n_] = ny_, nz[n_] = nz_;
    ++n_;
  }
  std::size_t size() const { return n_; }
  /// Sets the size to `count` (storage kept); the first `count` entries of
  /// each array are then the caller's to fill.
  void resize(std::size_t count) {
    n_ = 0;
    reserve_more(count);
    n_ = count;
  }

 private:
  std::size_t n_ = 0;
};

/// PCL's route for one pair: pcl::computePairFeatures then the binning of
/// local_fpfh (floor(11 · (f − lo) / (hi − lo)) in float, clamped).
PairBin exact_pair_bin(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const Eigen::Vector3f& p2,
                       const Eigen::Vector3f& n2);

/// atan2(y, x) to within 1e-6 rad (the kernel's polynomial, exposed for its test).
float approx_atan2(float y, float x);

/// exact_pair_bin(p1, n1, c[k], cn[k]) for every candidate k, into out
/// (resized to c.size()).
void pair_bins(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1, const PairCandidates& c,
               std::vector<PairBin>& out);

}  // namespace affmap::engine::perception::internal
