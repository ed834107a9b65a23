#include "engine/core/cloud.h"

#include <algorithm>

#include "engine/core/error.h"

namespace affmap::core {

std::size_t Cloud::valid_count() const {
  return static_cast<std::size_t>(
      std::count_if(points.begin(), points.end(), [](const Point& p) { return p.valid(); }));
}

void Cloud::validate() const {
  if (static_cast<std::size_t>(width) * height != points.size()) {
    throw Error("cloud is " + std::to_string(width) + "x" + std::to_string(height) + " but has " +
                std::to_string(points.size()) + " points");
  }
  if (!labels.empty() && labels.size() != points.size()) {
    throw Error("cloud has " + std::to_string(labels.size()) + " labels for " +
                std::to_string(points.size()) + " points");
  }
}

}  // namespace affmap::core
