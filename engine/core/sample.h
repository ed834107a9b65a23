#pragma once
/// @file
/// One labelled interaction, as the classifier learns it.

#include <cstdint>

#include "engine/core/feature.h"
#include "engine/core/label.h"

namespace affmap::core {

/// A feature with the label the effect detector (or an operator) gave it.
/// Later layers (explore, db) add the target point, primitive and outcome.
struct Sample {
  Feature feature;
  Label label = Label::no_effect;
  LabelSource source = LabelSource::detector;
  /// Iteration of the run that produced it; -1 when not from a run.
  std::int64_t iteration = -1;
};

}  // namespace affmap::core
