#pragma once
/// @file
/// The seed paper's protocol over many scenes (`affmap experiment
/// --scenes`): every affordance × replication on every scene, in parallel,
/// a composite affordance (lift) after the ones it requires on the same
/// scene, with that scene's best model of each.
///
/// OUT/scenes/<scene>/ holds what a one-scene experiment leaves in OUT
/// (scene.json, summary.csv, <affordance>/rep<r>/…, <affordance>/curves.png
/// and best.json, affordances.png/.ply); OUT holds the pooled results
/// (pooled_results.h): pooled.csv, pooled_summary.csv and, per affordance,
/// <affordance>/pooled_curves.csv and pooled.png. pooled.csv is written
/// again each time a scene is done, in the scenes' order, so it is the same
/// file whatever the number of jobs.

#include <cstdint>
#include <string>
#include <vector>

#include "server/run/scene_set.h"

namespace affmap::server {

struct SceneExperimentOptions {
  /// In order: a composite affordance after those it requires.
  std::vector<std::string> affordances;
  int replications = 4;
  std::int64_t iterations = 300;
  /// Replication r (from 0) uses seed + r, on every scene.
  std::int64_t seed = 1;
  /// The folder of the presets NAME.json.
  std::string configs;
  /// "" (the presets'), "cmm" or "random".
  std::string strategy;
  /// Runs at once.
  int jobs = 1;
  std::string out;
};

/// @throw affmap::Error before any run when a preset, the affordances'
///        order or a scene is bad; after writing all that ran, naming the
///        scene and affordance of each run that could not be built
void run_scene_experiment(const std::vector<SceneSource>& scenes, const SceneExperimentOptions& options);

}  // namespace affmap::server
