#pragma once
/// @file
/// The seed paper's exploration uncertainty.

namespace affmap::engine::cmm {

/// f(x) = −2x (ln(2x) − 1)      for x ≥ 0.5
/// f(x) = −4x² (ln(4x²) − 1)    for x < 0.5   (f(0) = 0, its limit)
/// f rises from 0 at x = 0 to its maximum 1 at x = 0.5, then falls to
/// 2(1 − ln 2) ≈ 0.614 at x = 1: the side of the minority class stays
/// interesting longer than the other.
/// @param x in [0, 1]
double uncertainty_function(double x);

/// u(x) for a predicted P(e|x) = probability: f(p) when the effect class has
/// no more samples than the other (|S_e| ≤ |S_ē|), f(1 − p) otherwise.
double uncertainty(double probability, bool effect_is_minority);

}  // namespace affmap::engine::cmm
