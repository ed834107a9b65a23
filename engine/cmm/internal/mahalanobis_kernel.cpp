#include "engine/cmm/internal/mahalanobis_kernel.h"

#include <algorithm>
#include <vector>

#include "engine/core/target_clones.h"

namespace affmap::engine::cmm::internal {
namespace {

// Points per block: p × kBlock centred values stay in the L1/L2 cache.
constexpr std::size_t kBlock = 64;

// One block of at most kBlock points. The loops over j are elementwise, so
// the vectoriser never reorders a floating-point sum.
AFFMAP_TARGET_CLONES
void block(const double* __restrict w, const double* __restrict mean,
           const double* __restrict points, std::size_t p, std::size_t m, std::size_t begin,
           std::size_t count, double* __restrict centred, double* __restrict d2) {
  for (std::size_t k = 0; k < p; ++k) {
    const double* src = points + k * m + begin;
    double* dst = centred + k * kBlock;
    const double mu = mean[k];
    for (std::size_t j = 0; j < count; ++j) dst[j] = src[j] - mu;
  }
  double acc[kBlock];
  double sum[kBlock];
  for (std::size_t j = 0; j < count; ++j) sum[j] = 0.0;
  for (std::size_t i = 0; i < p; ++i) {
    for (std::size_t j = 0; j < count; ++j) acc[j] = 0.0;
    const double* row = w + i * p;
    for (std::size_t k = 0; k <= i; ++k) {
      const double wik = row[k];
      const double* c = centred + k * kBlock;
      for (std::size_t j = 0; j < count; ++j) acc[j] += wik * c[j];
    }
    for (std::size_t j = 0; j < count; ++j) sum[j] += acc[j] * acc[j];
  }
  for (std::size_t j = 0; j < count; ++j) d2[begin + j] = sum[j];
}

}  // namespace

void mahalanobis_squared(const double* whitening, const double* mean, const double* points,
                         std::size_t p, std::size_t m, double* d2) {
  thread_local std::vector<double> centred;
  centred.resize(p * kBlock);
  for (std::size_t begin = 0; begin < m; begin += kBlock) {
    block(whitening, mean, points, p, m, begin, std::min(kBlock, m - begin), centred.data(), d2);
  }
}

}  // namespace affmap::engine::cmm::internal
