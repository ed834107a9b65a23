#include "engine/explore/exploration_options.h"


#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::engine::explore {

namespace {

using core::show;

Coverage coverage_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("exploration.coverage must be an object");
  Coverage c;
  for (const auto& [key, value] : json.items()) {
    double* field = key == "radius" ? &c.radius : key == "visits" ? &c.visits : key == "floor" ? &c.floor : nullptr;
    if (field == nullptr) throw Error("unknown key exploration.coverage." + key + " (expected radius, visits, floor)");
    if (!value.is_number()) throw Error("exploration.coverage." + key + " must be a number");
    *field = value.get<double>();
  }
  return c;
}

}  // namespace

void ExplorationOptions::validate() const {
  if (max_unreachable_per_scene < 1 || max_unreachable_per_scene > 10000) {
    throw Error("exploration.max_unreachable_per_scene must be in [1, 10000], got " +
                std::to_string(max_unreachable_per_scene));
  }
  if (!(max_thickness == 0.0 || (max_thickness >= 0.001 && max_thickness <= 0.5))) {
    throw Error("exploration.max_thickness must be 0 or in [0.001, 0.5] m, got " + show(max_thickness));
  }
  if (min_points < 0 || min_points > 100000) {
    throw Error("exploration.min_points must be 0 or in [1, 100000], got " + std::to_string(min_points));
  }
  if (!(coverage.radius == 0.0 || (coverage.radius >= 0.005 && coverage.radius <= 1.0))) {
    throw Error("exploration.coverage.radius must be 0 or in [0.005, 1] m, got " + show(coverage.radius));
  }
  if (!(coverage.visits > 0.0 && coverage.visits <= 1000.0)) {
    throw Error("exploration.coverage.visits must be in (0, 1000], got " + show(coverage.visits));
  }
  if (!(coverage.floor >= 0.0 && coverage.floor <= 10.0)) {
    throw Error("exploration.coverage.floor must be in [0, 10], got " + show(coverage.floor));
  }
}

nlohmann::json to_json(const ExplorationOptions& options) {
  return {{"strategy", options.strategy == Strategy::cmm ? "cmm" : "random"},
          {"max_unreachable_per_scene", core::as_written(options.max_unreachable_per_scene)},
          {"max_thickness", core::as_written(options.max_thickness)},
          {"min_points", core::as_written(options.min_points)},
          {"coverage",
           {{"radius", core::as_written(options.coverage.radius)}, {"visits", core::as_written(options.coverage.visits)}, {"floor", core::as_written(options.coverage.floor)}}}};
}

ExplorationOptions exploration_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("exploration must be an object");
  ExplorationOptions options;
  for (const auto& [key, value] : json.items()) {
    if (key == "strategy") {
      const std::string text = value.is_string() ? value.get<std::string>() : "";
      if (text == "cmm") {
        options.strategy = Strategy::cmm;
      } else if (text == "random") {
        options.strategy = Strategy::random;
      } else {
        throw Error("exploration.strategy must be \"cmm\" or \"random\"");
      }
    } else if (key == "max_unreachable_per_scene") {
      if (!value.is_number_integer()) {
        throw Error("exploration.max_unreachable_per_scene must be an integer");
      }
      const auto n = value.get<long long>();
      if (n < 1 || n > 10000) {
        throw Error("exploration.max_unreachable_per_scene must be in [1, 10000], got " +
                    std::to_string(n));
      }
      options.max_unreachable_per_scene = static_cast<int>(n);
    } else if (key == "max_thickness") {
      if (!value.is_number()) throw Error("exploration.max_thickness must be a number");
      options.max_thickness = value.get<double>();
    } else if (key == "min_points") {
      if (!value.is_number_integer()) throw Error("exploration.min_points must be an integer");
      const auto n = value.get<long long>();
      if (n < 0 || n > 100000) {
        throw Error("exploration.min_points must be 0 or in [1, 100000], got " + std::to_string(n));
      }
      options.min_points = static_cast<int>(n);
    } else if (key == "coverage") {
      options.coverage = coverage_from_json(value);
    } else {
      throw Error("unknown key exploration." + key + " (expected strategy, max_unreachable_per_scene, max_thickness, min_points, coverage)");
    }
  }
  options.validate();
  return options;
}

}  // namespace affmap::engine::explore
