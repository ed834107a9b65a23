#include "engine/explore/exploration_options.h"

#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::engine::explore {

using core::show;

namespace {

constexpr const char* kKind = "exploration";

Strategy strategy_from_name(const std::string& name) {
  if (name == "cmm") return Strategy::cmm;
  if (name == "random") return Strategy::random;
  throw Error("exploration option strategy must be \"cmm\" or \"random\", got \"" + name + "\"");
}

}  // namespace

void ExplorationOptions::validate() const {
  core::check_range(kKind, "max_unreachable_per_scene", max_unreachable_per_scene, 1, 10000);
  if (!(max_thickness == 0.0 || (max_thickness >= 0.001 && max_thickness <= 0.5))) {
    throw Error("exploration option max_thickness must be 0 or in [0.001, 0.5] m, got " + show(max_thickness));
  }
  core::check_range(kKind, "min_points", min_points, 0, 100000);
  if (!(min_facing == 0.0 || (min_facing >= 0.01 && min_facing <= 0.9))) {
    throw Error("exploration option min_facing must be 0 or in [0.01, 0.9] (a cosine), got " + show(min_facing));
  }
  core::check_range(kKind, "density", density, 0.0, 4.0);
  core::check_range(kKind, "novelty", novelty, 0.0, 4.0);
  if (!(coverage.radius == 0.0 || (coverage.radius >= 0.005 && coverage.radius <= 1.0))) {
    throw Error("exploration option coverage.radius must be 0 or in [0.005, 1] m, got " + show(coverage.radius));
  }
  core::check_range(kKind, "coverage.visits", coverage.visits, 0.0, 1000.0, core::LowerBound::open);
  core::check_range(kKind, "coverage.floor", coverage.floor, 0.0, 10.0);
}

nlohmann::json to_json(const ExplorationOptions& options) {
  return {{"strategy", options.strategy == Strategy::cmm ? "cmm" : "random"},
          {"max_unreachable_per_scene", core::as_written(options.max_unreachable_per_scene)},
          {"max_thickness", core::as_written(options.max_thickness)},
          {"min_points", core::as_written(options.min_points)},
          {"min_facing", core::as_written(options.min_facing)},
          {"density", core::as_written(options.density)},
          {"novelty", core::as_written(options.novelty)},
          {"coverage",
           {{"radius", core::as_written(options.coverage.radius)}, {"visits", core::as_written(options.coverage.visits)}, {"floor", core::as_written(options.coverage.floor)}}}};
}

ExplorationOptions exploration_from_json(const nlohmann::json& json) {
  ExplorationOptions o;
  core::read_options(
      json, kKind,
      {{"strategy", core::OptionField::Named{[&o](const std::string& name) { o.strategy = strategy_from_name(name); }}},
       {"max_unreachable_per_scene", core::OptionField::Integer{&o.max_unreachable_per_scene, 1, 10000}},
       {"max_thickness", &o.max_thickness},
       {"min_points", core::OptionField::Integer{&o.min_points, 0, 100000}},
       {"min_facing", &o.min_facing},
       {"density", &o.density},
       {"novelty", &o.novelty}},
      [&o](const std::string& key, const nlohmann::json& value) {
        if (key != "coverage") return false;
        core::read_options(value, kKind,
                           {{"radius", &o.coverage.radius}, {"visits", &o.coverage.visits}, {"floor", &o.coverage.floor}},
                           {}, "coverage.");
        return true;
      },
      "", "strategy, max_unreachable_per_scene, max_thickness, min_points, min_facing, density, novelty, coverage");
  o.validate();
  return o;
}

}  // namespace affmap::engine::explore
