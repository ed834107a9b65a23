#include "engine/cmm/uncertainty.h"

#include <cmath>

#include "engine/core/error.h"

namespace affmap::engine::cmm {

double uncertainty_function(double x) {
  AFFMAP_CHECK(x >= 0.0 && x <= 1.0);
  if (x >= 0.5) return -2.0 * x * (std::log(2.0 * x) - 1.0);
  if (x == 0.0) return 0.0;
  const double x2 = 4.0 * x * x;
  return -x2 * (std::log(x2) - 1.0);
}

double uncertainty(double probability, bool effect_is_minority) {
  return uncertainty_function(effect_is_minority ? probability : 1.0 - probability);
}

}  // namespace affmap::engine::cmm
