#pragma once
/// @file
/// The experiment's closing figure: one scene painted with the affordances
/// map of the best classifiers (seed paper, Fig. "affordances map").

#include <cstdint>
#include <string>
#include <vector>

#include "engine/explore/experiment_config.h"

namespace affmap::server {

struct FigureLayer {
  std::string name;
  /// A run.json (its config gives the colour and requirements, its model the scores).
  std::string run_json;
};

/// Observes one scene with the robot and perception of `scene_config` (an
/// experiment preset), scores it with every layer's model (a composite
/// affordance multiplied by the layers it requires), merges the relevance
/// maps (threshold 0.5) and writes DIR/affordances.ply (every point, coloured)
/// and DIR/affordances.png (top view with a colour legend).
/// @throw affmap::Error when a file cannot be read or written
void write_affordances_figure(const std::string& dir, const std::string& scene_config,
                              const std::vector<FigureLayer>& layers, std::uint64_t seed);
/// The same with the preset given (its robot section says which scene).
void write_affordances_figure(const std::string& dir, const engine::explore::ExperimentConfig& scene_config,
                              const std::vector<FigureLayer>& layers, std::uint64_t seed);

}  // namespace affmap::server
