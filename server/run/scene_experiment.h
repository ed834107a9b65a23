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
#include <functional>
#include <string>
#include <vector>

#include "engine/explore/experiment_config.h"
#include "server/run/headless.h"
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
  /// ExperimentConfig::metrics_every of every run; 0: the presets'.
  std::int64_t metrics_every = 0;
  /// Runs at once.
  int jobs = 1;
  std::string out;
  /// Makes one replication's result from its config and run folder. Empty:
  /// run it here (run_to_folder, files only). A sweep's collection gives
  /// one that reads the task's store back (and resumes what is not done).
  std::function<ReplicationResult(const engine::explore::ExperimentConfig& config, const std::string& dir)> runner;
  /// The scenes' files are already in OUT/scenes/<scene>/scene.json (a
  /// sweep's task or collection): they are read, never written again.
  bool scenes_written = false;
};

/// One replication of the protocol: a task of a sweep.
struct ProtocolTask {
  std::string scene, affordance;
  /// From 1; the run's seed is options.seed + replication - 1.
  int replication = 1;
  std::int64_t seed = 1;
  /// Its run folder, OUT/scenes/<scene>/<affordance>/rep<replication>.
  std::string dir;
  /// The affordances whose best model on the same scene it needs.
  std::vector<std::string> requires_;
};

/// Every replication of the protocol, numbered scene by scene, then by
/// affordance in order, then by replication.
/// @throw affmap::Error as run_scene_experiment() before any run
std::vector<ProtocolTask> protocol_tasks(const std::vector<SceneSource>& scenes, const SceneExperimentOptions& options);

/// @throw affmap::Error before any run when a preset, the affordances'
///        order or a scene is bad; after writing all that ran, naming the
///        scene and affordance of each run that could not be built
void run_scene_experiment(const std::vector<SceneSource>& scenes, const SceneExperimentOptions& options);

/// Runs task `index` of protocol_tasks() by itself, with options.runner. The
/// affordances it requires must be done on its scene: `done(dir)` gives the
/// result of each of their replications (and throws when one is not done);
/// their best model is chosen exactly as run_scene_experiment() chooses it
/// and written to OUT/scenes/<scene>/<affordance>/best.json (atomically:
/// tasks of the same scene may do it at once).
/// @throw affmap::Error naming what is not done or cannot be built
ReplicationResult run_protocol_task(const std::vector<SceneSource>& scenes, const SceneExperimentOptions& options,
                                    std::size_t index,
                                    const std::function<ReplicationResult(const std::string& dir)>& done);

}  // namespace affmap::server
