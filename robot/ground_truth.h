#pragma once
/// @file
/// The ground truth of a scene's affordances, for the metrics only: a
/// side door that the simulator (or an annotated recording) offers and that
/// the learner never sees.

#include <cstdint>
#include <string_view>
#include <vector>

#include "engine/core/cloud.h"

namespace affmap::robot {

class GroundTruth {
 public:
  GroundTruth() = default;
  GroundTruth(const GroundTruth&) = delete;
  GroundTruth& operator=(const GroundTruth&) = delete;
  virtual ~GroundTruth() = default;

  /// One value per point of `cloud` (camera frame, as observe() returns it,
  /// or any subset such as supervoxel centroids): 1 where the point lies on
  /// something that affords `affordance` ("push", "press" or "lift") in
  /// the current state of the scene, 0 elsewhere and on missing points.
  /// @throw affmap::Error on an unknown affordance
  virtual std::vector<std::uint8_t> ground_truth(std::string_view affordance,
                                                 const core::Cloud& cloud) const = 0;
};

}  // namespace affmap::robot
