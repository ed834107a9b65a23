#pragma once
/// @file
/// The effect detectors of the seed paper as EffectDetector implementations,
/// over the perception engine's pure detectors.

#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "engine/explore/affordance_spec.h"
#include "engine/explore/effect_detector.h"
#include "engine/perception/change_detector.h"
#include "engine/perception/gripper_detector.h"
#include "engine/perception/screen_detector.h"
#include "engine/perception/workspace.h"

namespace affmap::engine::explore {

/// Options of every detector kind (only the run's kind is used).
struct DetectorOptions {
  perception::ChangeOptions change;
  perception::ScreenOptions screen;
  perception::GripperOptions gripper;
};

/// {"change": {...}, "screen": {...}, "gripper": {"closed_opening": …}}
nlohmann::json to_json(const DetectorOptions& options);
/// @throw affmap::Error on an unknown key or a bad value, naming it ("detectors.<kind>...")
DetectorOptions detectors_from_json(const nlohmann::json& json);

/// Push: the target supervoxel changed between the clouds before and after
/// (both cropped to the same workspace, ChangeDetector::crop_after).
/// Undecided when none of the target's points is visible after (every one
/// hidden behind a surface that was already there, or without depth).
class ChangeEffectDetector final : public EffectDetector {
 public:
  ChangeEffectDetector(perception::ChangeOptions options, perception::WorkspaceBox workspace);
  Detection detect(const EffectEvidence& evidence) override;

 private:
  perception::ChangeDetector detector_;
  perception::WorkspaceBox workspace_;
};

/// Press: the status screen turned green. It must read red before the press
/// (a screen still green from an earlier press proves nothing) and red or
/// green after; anything else is undecided. Without a configured region the
/// display is located (perception::locate_screen) on the "before" image of
/// each interaction and read there in both images: nothing is kept between
/// interactions, so a resumed run decides as an uninterrupted one. No
/// display found is undecided, with the locator's reason.
class ScreenEffectDetector final : public EffectDetector {
 public:
  /// @param workspace the perception's crop, for locate.within_workspace
  explicit ScreenEffectDetector(perception::ScreenOptions options, perception::WorkspaceBox workspace = {});
  /// @throw affmap::Error when an observation has no RGB image, or
  ///        within_workspace is set and the before cloud is not registered
  ///        with the image
  Detection detect(const EffectEvidence& evidence) override;
  /// While the display reads green (a recent press), wait for it to turn red.
  std::optional<Wait> wait_before(const core::Observation& before) override;

 private:
  /// The options with the display's region: the configured one, or where
  /// it is found in `observation`; nullopt with `why_not` when not found.
  std::optional<perception::ScreenOptions> located(const core::Observation& observation,
                                                   std::string& why_not) const;

  perception::ScreenOptions options_;
  perception::WorkspaceBox workspace_;
};

/// Lift: the gripper did not close fully (the outcome's opening, else the
/// after observation's). Undecided when neither reports one.
class GripperEffectDetector final : public EffectDetector {
 public:
  explicit GripperEffectDetector(perception::GripperOptions options);
  Detection detect(const EffectEvidence& evidence) override;

 private:
  perception::GripperOptions options_;
};

/// The detector an affordance asks for.
/// @param workspace the perception's crop, for the change detector
std::unique_ptr<EffectDetector> make_detector(DetectorKind kind, const DetectorOptions& options,
                                              const perception::WorkspaceBox& workspace);

}  // namespace affmap::engine::explore
