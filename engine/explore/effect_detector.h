#pragma once
/// @file
/// The seam between an action and its label: an effect detector decides, from
/// observations only, whether the action had its effect.

#include <memory>
#include <optional>

#include "engine/core/action.h"
#include "engine/core/label.h"
#include "engine/core/observation.h"
#include "engine/explore/scene.h"

namespace affmap::engine::explore {

/// Everything a detector may look at. References live for the call only.
struct EffectEvidence {
  const Scene& before;
  const core::Segment& target;
  const core::Action& action;
  const core::Outcome& outcome;
  const core::Observation& after;
};

class EffectDetector {
 public:
  EffectDetector() = default;
  EffectDetector(const EffectDetector&) = delete;
  EffectDetector& operator=(const EffectDetector&) = delete;
  virtual ~EffectDetector() = default;

  /// @return the label, or nullopt when a person must answer (the operator
  ///         detector) — the exploration then waits for Explorer::label()
  /// @throw affmap::Error when the evidence is unusable (e.g. no RGB image
  ///        for a screen detector)
  virtual std::optional<core::Label> detect(const EffectEvidence& evidence) = 0;
};

/// The detector of a run whose labels come from a person.
class OperatorDetector final : public EffectDetector {
 public:
  std::optional<core::Label> detect(const EffectEvidence&) override { return std::nullopt; }
};

}  // namespace affmap::engine::explore
