#pragma once
/// @file
/// How targets are chosen.

#include <nlohmann/json_fwd.hpp>

namespace affmap::engine::explore {

enum class Strategy {
  cmm,    ///< the seed paper: roulette on u(x)·(1 − c(x)), filtered by requirements
  random  ///< baseline: uniform over the supervoxels
};

struct ExplorationOptions {
  Strategy strategy = Strategy::cmm;
  /// Targets that may be found unreachable in one scene before the scene is
  /// given up (observed anew). Range [1, 10000].
  int max_unreachable_per_scene = 50;

  /// @throw affmap::Error naming the field and value
  void validate() const;
};

nlohmann::json to_json(const ExplorationOptions& options);
/// @throw affmap::Error on an unknown key or a bad value, naming it ("exploration.<key>")
ExplorationOptions exploration_from_json(const nlohmann::json& json);

}  // namespace affmap::engine::explore
