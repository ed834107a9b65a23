#include "engine/core/feature.h"

#include <cmath>
#include <string>

#include "engine/core/error.h"

namespace affmap::core {

void validate_feature(const Feature& feature, std::size_t dimension, std::string_view what) {
  if (static_cast<std::size_t>(feature.size()) != dimension) {
    throw Error(std::string(what) + ": feature has " + std::to_string(feature.size()) +
                " values, expected " + std::to_string(dimension));
  }
  for (Eigen::Index i = 0; i < feature.size(); ++i) {
    if (!std::isfinite(feature[i])) {
      throw Error(std::string(what) + ": feature value " + std::to_string(i) + " is " +
                  (std::isnan(feature[i]) ? "NaN" : "infinite"));
    }
  }
}

}  // namespace affmap::core
