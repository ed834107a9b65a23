#pragma once
/// @file
/// The hot loop of prediction: squared Mahalanobis distances of many points
/// under one Gaussian, on raw arrays so that it can be compiled for several
/// instruction sets and picked at run time.

#include <cstddef>

namespace affmap::engine::cmm::internal {

/// d2[j] = |W (x_j − μ)|² for j in [0, m).
///
/// The sum over dimensions is done in the same order for every point and on
/// every instruction set (vectorisation runs across points only), so results
/// are bit-identical between the SIMD and the plain build.
///
/// @param whitening W = L⁻¹, the inverse of the covariance's Cholesky factor,
///        lower triangular, p×p row-major (the upper part is not read)
/// @param mean μ, p values
/// @param points dimension-major: value k of point j at points[k*m + j]
/// @param p dimension, m number of points
/// @param d2 output, m values
void mahalanobis_squared(const double* whitening, const double* mean, const double* points,
                         std::size_t p, std::size_t m, double* d2);

}  // namespace affmap::engine::cmm::internal
