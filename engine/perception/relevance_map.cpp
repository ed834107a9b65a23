#include "engine/perception/relevance_map.h"

#include <cmath>
#include <sstream>

#include "engine/core/error.h"

namespace affmap::engine::perception {
namespace {

float checked(double p, Eigen::Index i) {
  if (!(p >= 0.0 && p <= 1.0)) {
    std::ostringstream out;
    out << "scorer returned " << p << " for supervoxel " << i << "; a probability must be in [0, 1]";
    throw Error(out.str());
  }
  return static_cast<float>(p);
}

}  // namespace

Eigen::VectorXf relevance_map(const Eigen::MatrixXf& features, const Scorer& scorer) {
  Eigen::VectorXf map(features.cols());
  for (Eigen::Index i = 0; i < features.cols(); ++i) {
    map[i] = checked(scorer(features.col(i)), i);
  }
  return map;
}

Eigen::VectorXf relevance_map(const Eigen::MatrixXf& features, const BatchScorer& scorer) {
  const Eigen::VectorXd p = scorer(features);
  if (p.size() != features.cols()) {
    throw Error("scorer returned " + std::to_string(p.size()) + " values for " +
                std::to_string(features.cols()) + " supervoxels");
  }
  Eigen::VectorXf map(p.size());
  for (Eigen::Index i = 0; i < p.size(); ++i) map[i] = checked(p[i], i);
  return map;
}

Eigen::VectorXf compose(const Eigen::VectorXf& own, const std::vector<Eigen::VectorXf>& required) {
  Eigen::VectorXf out = own;
  for (std::size_t k = 0; k < required.size(); ++k) {
    if (required[k].size() != own.size()) {
      throw Error("required relevance map " + std::to_string(k) + " has " +
                  std::to_string(required[k].size()) + " supervoxels, the affordance's has " +
                  std::to_string(own.size()));
    }
    out = out.cwiseProduct(required[k]);
  }
  return out;
}

std::vector<float> to_points(const core::Segmentation& segmentation, const Eigen::VectorXf& map,
                             std::size_t point_count, float outside) {
  if (static_cast<std::size_t>(map.size()) != segmentation.segments.size()) {
    throw Error("map has " + std::to_string(map.size()) + " values for " +
                std::to_string(segmentation.segments.size()) + " supervoxels");
  }
  std::vector<float> values(point_count, outside);
  for (const core::Segment& s : segmentation.segments) {
    for (std::uint32_t i : s.point_indices) {
      if (i >= point_count) {
        throw Error("segment " + std::to_string(s.id) + " has point index " + std::to_string(i) +
                    " beyond the cloud's " + std::to_string(point_count) + " points");
      }
      values[i] = map[s.id];
    }
  }
  return values;
}

}  // namespace affmap::engine::perception
