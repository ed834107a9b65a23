#pragma once
/// @file
/// One observed scene as the exploration works on it.

#include <functional>

#include <Eigen/Core>

#include "engine/core/observation.h"
#include "engine/core/segmentation.h"

namespace affmap::engine::explore {

/// An observation, its supervoxels and their features (one column per
/// segment, in segment id order).
struct Scene {
  core::Observation observation;
  core::Segmentation segmentation;
  Eigen::MatrixXf features;

  std::size_t size() const { return segmentation.segments.size(); }
};

/// Segments and describes an observation (the perception pipeline: DESIGN.md
/// steps 2–3). A function so that tests and replays can provide their own.
/// @throw affmap::Error on an unusable observation
using SceneDescriber = std::function<Scene(core::Observation)>;

}  // namespace affmap::engine::explore
