#pragma once
/// @file
/// A Run from an experiment config: robot, perception pipeline, detector,
/// required models, explorer. Shared by `affmap run`, `affmap experiment`
/// and the server's run manager.

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/explore/experiment_config.h"
#include "server/run/robot_factory.h"
#include "server/run/holdout_evaluation.h"
#include "server/run/run.h"

namespace affmap::server {

/// The required affordances' models, from the config's "requirements":
///   "requirements": {"push": {"model": "path"}}
/// where the path is a model state (`affmap cmm train --out`) or a run.json
/// (its "model").
/// @param base_dir relative paths are taken from here (the config's folder)
/// @throw affmap::Error naming the requirement and the file
std::vector<engine::explore::Requirement> load_requirements(
    const engine::explore::ExperimentConfig& config, const std::string& base_dir);

struct BuiltRun {
  std::unique_ptr<Run> run;
  /// What was built: robot description, seeds (for run.json).
  nlohmann::json description;
  /// Held-out recorded scenes for evaluation (replay), described already.
  std::vector<HeldOutScene> held_out;
};

/// @throw affmap::Error from any part, naming it
BuiltRun build_run(const engine::explore::ExperimentConfig& config, const RobotChoice& robot,
                   std::vector<engine::explore::Requirement> requirements);

/// A stored run's "config" (db::NewRun::config): everything needed to
/// rebuild it, including the required models themselves (a resume must not
/// depend on other files):
///   {"experiment": {...}, "robot": "sim", "required_models": {"push": {...}}}
nlohmann::json stored_run_config(const engine::explore::ExperimentConfig& config,
                                 const RobotChoice& robot,
                                 const std::vector<engine::explore::Requirement>& requirements);

struct StoredRunConfig {
  engine::explore::ExperimentConfig config;
  RobotChoice robot;
  std::vector<engine::explore::Requirement> requirements;
};

/// Reads back stored_run_config().
/// @param id the run, for messages
/// @throw affmap::Error when it was not written by stored_run_config() or
///        does not parse, naming the run and what is wrong
StoredRunConfig parse_stored_run_config(const nlohmann::json& stored, std::int64_t id);

/// run.json: the config (defaults explicit), what was built, the outcome
/// (status, iterations, error), the program's version and the final model.
nlohmann::json run_record(const engine::explore::ExperimentConfig& config,
                          const nlohmann::json& description, const std::string& status,
                          const std::string& error, const Run& run);

}  // namespace affmap::server
