#include "engine/explore/effect_detectors.h"

#include <cstdio>
#include <utility>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"
#include "engine/perception/screen_locator.h"

namespace affmap::engine::explore {
namespace {

perception::GripperOptions gripper_from_json(const nlohmann::json& json) {
  perception::GripperOptions options;
  core::read_options(json, "gripper detector",
                     {{"closed_opening", &options.closed_opening}, {"max_shortfall", &options.max_shortfall}});
  options.validate();
  return options;
}

template <typename Parse>
auto section(const nlohmann::json& value, const std::string& key, Parse&& parse) {
  try {
    return parse(value);
  } catch (const Error& e) {
    throw Error("detectors." + key + ": " + e.what());
  }
}

std::string percent(float v) {
  char text[16];
  std::snprintf(text, sizeof text, "%.0f%%", 100.0 * v);
  return text;
}

}  // namespace

nlohmann::json to_json(const DetectorOptions& options) {
  return {{"change", perception::to_json(options.change)},
          {"screen", perception::to_json(options.screen)},
          {"gripper", {{"closed_opening", core::as_written(options.gripper.closed_opening)},
                       {"max_shortfall", core::as_written(options.gripper.max_shortfall)}}}};
}

DetectorOptions detectors_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("detectors must be an object");
  DetectorOptions options;
  for (const auto& [key, value] : json.items()) {
    if (key == "change") {
      options.change = section(value, key, perception::change_options_from_json);
    } else if (key == "screen") {
      options.screen = section(value, key, perception::screen_options_from_json);
    } else if (key == "gripper") {
      options.gripper = section(value, key, gripper_from_json);
    } else {
      throw Error("unknown key detectors." + key + " (expected change, screen, gripper)");
    }
  }
  return options;
}

ChangeEffectDetector::ChangeEffectDetector(perception::ChangeOptions options,
                                           perception::WorkspaceBox workspace)
    : detector_(std::move(options)), workspace_(std::move(workspace)) {
  workspace_.validate();
}

Detection ChangeEffectDetector::detect(const EffectEvidence& e) {
  const core::Cloud& before = e.before.observation.cloud;
  const core::Cloud after = detector_.crop_after(e.after.cloud, before, workspace_);
  const perception::ChangeResult r =
      detector_.options().surface_colour_distance == 0.0f
          ? detector_.detect(before, after, e.target)
          : detector_.detect_on_surface(before, after, e.before.segmentation, e.target.id);
  if (r.decided) return Detection::of(r.changed);
  if (r.valid_points == 0) return Detection::undecided("the target has no valid point in the before cloud");
  return Detection::undecided("nothing of the target is visible after the action: of its " +
                              std::to_string(r.valid_points) + " points, " + std::to_string(r.occluded_points) +
                              " are hidden behind surfaces that were already there and " +
                              std::to_string(r.unseen_points) + " have no depth");
}

ScreenEffectDetector::ScreenEffectDetector(perception::ScreenOptions options, perception::WorkspaceBox workspace)
    : options_(std::move(options)), workspace_(std::move(workspace)) {
  options_.validate();
  workspace_.validate();
}

std::optional<perception::ScreenOptions> ScreenEffectDetector::located(const core::Observation& observation,
                                                                      std::string& why_not) const {
  perception::ScreenOptions options = options_;
  if (options.region.is_set()) return options;
  const bool within = options.locate.within_workspace;
  const perception::ScreenLocation where = perception::locate_screen(
      *observation.rgb, options, within ? &observation.cloud : nullptr, within ? &workspace_ : nullptr);
  if (!where.region) {
    why_not = where.why_not;
    return std::nullopt;
  }
  options.region = *where.region;
  return options;
}

Detection ScreenEffectDetector::detect(const EffectEvidence& e) {
  if (!e.before.observation.rgb || !e.after.rgb) {
    throw Error("the screen detector needs the camera's RGB image, and the robot sent none");
  }
  using perception::ScreenState;
  std::string why_not;
  const std::optional<perception::ScreenOptions> options = located(e.before.observation, why_not);
  if (!options) return Detection::undecided("no status display found in the image: " + why_not);
  const perception::ScreenReading before = perception::read_screen(*e.before.observation.rgb, *options);
  if (before.state != ScreenState::red) {
    return Detection::undecided("the screen read " + std::string(perception::to_string(before.state)) +
                                " before the press, not red");
  }
  const perception::ScreenReading after = perception::read_screen(*e.after.rgb, *options);
  if (after.state == ScreenState::unknown) {
    return Detection::undecided("the screen read unknown after the press (red " + percent(after.red) +
                                ", green " + percent(after.green) + ")");
  }
  return Detection::of(after.state == ScreenState::green);
}

std::optional<Wait> ScreenEffectDetector::wait_before(const core::Observation& before) {
  if (options_.wait_seconds <= 0.0f) return std::nullopt;
  if (!before.rgb) throw Error("the screen detector needs the camera's RGB image, and the robot sent none");
  std::string why_not;
  const std::optional<perception::ScreenOptions> options = located(before, why_not);
  // Not found, or unreadable: waiting would not help; detect() says why.
  if (!options) return std::nullopt;
  const perception::ScreenReading reading = perception::read_screen(*before.rgb, *options);
  if (reading.state != perception::ScreenState::green) return std::nullopt;
  return Wait{"the screen to read red before the press (it reads green, " + percent(reading.green) + ")",
              options_.wait_step_seconds, options_.wait_seconds};
}

GripperEffectDetector::GripperEffectDetector(perception::GripperOptions options)
    : options_(options) {
  options_.validate();
}

Detection GripperEffectDetector::detect(const EffectEvidence& e) {
  const std::optional<double> opening =
      e.outcome.gripper_opening ? e.outcome.gripper_opening : e.after.gripper_opening;
  if (!opening) return Detection::undecided("the robot reported no gripper opening");
  return Detection::of(perception::lifted(*opening, e.outcome.shortfall, options_));
}

std::unique_ptr<EffectDetector> make_detector(DetectorKind kind, const DetectorOptions& options,
                                              const perception::WorkspaceBox& workspace) {
  switch (kind) {
    case DetectorKind::change:
      return std::make_unique<ChangeEffectDetector>(options.change, workspace);
    case DetectorKind::screen: return std::make_unique<ScreenEffectDetector>(options.screen, workspace);
    case DetectorKind::gripper: return std::make_unique<GripperEffectDetector>(options.gripper);
    case DetectorKind::operator_: return std::make_unique<OperatorDetector>();
  }
  AFFMAP_CHECK(false);
  return nullptr;
}

}  // namespace affmap::engine::explore
