#pragma once
/// @file
/// The seam between an action and its label: an effect detector decides, from
/// observations only, whether the action had its effect.

#include <memory>
#include <optional>
#include <string>
#include <utility>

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

/// A detector's decision.
struct Detection {
  enum class Kind {
    labelled,      ///< `label` holds the answer
    ask_operator,  ///< a person must answer (Explorer::label())
    undecided      ///< the evidence does not say (e.g. the screen is hidden):
                   ///< recorded with `reason`, not learnt
  };
  Kind kind = Kind::labelled;
  core::Label label = core::Label::no_effect;
  std::string reason;

  static Detection of(core::Label label) { return {Kind::labelled, label, {}}; }
  static Detection of(bool effect) { return of(effect ? core::Label::effect : core::Label::no_effect); }
  static Detection operator_needed() { return {Kind::ask_operator, core::Label::no_effect, {}}; }
  static Detection undecided(std::string why) {
    return {Kind::undecided, core::Label::no_effect, std::move(why)};
  }
};

/// What a detector awaits in the scene before the action can be read (the
/// status screen back to red after the last press).
struct Wait {
  std::string reason;         ///< what is awaited, and what is seen instead
  double step_seconds = 1.0;  ///< how long the robot waits before looking again
  double max_seconds = 0.0;   ///< after this long in all the action goes ahead
};

class EffectDetector {
 public:
  EffectDetector() = default;
  EffectDetector(const EffectDetector&) = delete;
  EffectDetector& operator=(const EffectDetector&) = delete;
  virtual ~EffectDetector() = default;

  /// @throw affmap::Error when the evidence is unusable for this detector
  ///        (e.g. the robot sends no RGB image to a screen detector)
  virtual Detection detect(const EffectEvidence& evidence) = 0;

  /// Whether the robot should wait and look again before acting on this
  /// observation; nothing by default. Never learns or labels anything.
  /// @throw affmap::Error as detect() on unusable evidence
  virtual std::optional<Wait> wait_before(const core::Observation& before) {
    (void)before;
    return std::nullopt;
  }
};

/// The detector of a run whose labels come from a person.
class OperatorDetector final : public EffectDetector {
 public:
  Detection detect(const EffectEvidence&) override { return Detection::operator_needed(); }
};

}  // namespace affmap::engine::explore
