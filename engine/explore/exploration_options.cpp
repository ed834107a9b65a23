#include "engine/explore/exploration_options.h"

#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace affmap::engine::explore {

void ExplorationOptions::validate() const {
  if (max_unreachable_per_scene < 1 || max_unreachable_per_scene > 10000) {
    throw Error("exploration.max_unreachable_per_scene must be in [1, 10000], got " +
                std::to_string(max_unreachable_per_scene));
  }
}

nlohmann::json to_json(const ExplorationOptions& options) {
  return {{"strategy", options.strategy == Strategy::cmm ? "cmm" : "random"},
          {"max_unreachable_per_scene", options.max_unreachable_per_scene}};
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
    } else {
      throw Error("unknown key exploration." + key + " (expected strategy, max_unreachable_per_scene)");
    }
  }
  options.validate();
  return options;
}

}  // namespace affmap::engine::explore
