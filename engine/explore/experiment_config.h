#pragma once
/// @file
/// One experiment preset (configs/experiments/*.json): every parameter of
/// perception, classifier, detectors and exploration of a run, validated in
/// one place. The same JSON is what the server's API accepts.
///
/// {
///   "name": "push",                       // optional, a label for outputs
///   "affordance": {...},                  // AffordanceSpec
///   "classifier": {...},                  // cmm::Options (seed comes from "seed")
///   "exploration": {...},                 // ExplorationOptions
///   "perception": {...},                  // PerceptionOptions
///   "detectors": {...},                   // DetectorOptions
///   "iterations": 300,                    // interactions of one run
///   "seed": 1,                            // seed of the run (all its generators)
///   "robot": {...},                       // robot adapters' settings (server side)
///   "requirements": {"push": {...}}       // where required models come from (server side)
/// }
///
/// The engine does not know robots or stores, so "robot" and "requirements"
/// are kept as JSON for the server to interpret and validate.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/cmm/options.h"
#include "engine/explore/affordance_spec.h"
#include "engine/explore/effect_detectors.h"
#include "engine/explore/exploration_options.h"
#include "engine/explore/perception_pipeline.h"

namespace affmap::engine::explore {

struct ExperimentConfig {
  std::string name;
  AffordanceSpec affordance;
  cmm::Options classifier;
  ExplorationOptions exploration;
  PerceptionOptions perception;
  DetectorOptions detectors;
  /// Range [1, 100000].
  std::int64_t iterations = 300;
  /// The ground truth, and the metrics against it, are taken at every this
  /// many iterations and at the last (1: at every one). Nothing the run
  /// learns depends on it; a larger value saves the simulator's rollouts
  /// in long sweeps, leaving the other iterations' metrics empty. Range
  /// [1, 100000].
  std::int64_t metrics_every = 1;
  std::uint64_t seed = 0;
  nlohmann::json robot = nlohmann::json::object();
  nlohmann::json requirements = nlohmann::json::object();

  /// Seed of one of the run's generators, derived from `seed` and a fixed
  /// name ("explorer", "classifier", "robot"...), so that components draw
  /// independent streams and a run is reproduced from its one seed.
  std::uint64_t seed_for(const std::string& component) const;

  /// @throw affmap::Error naming the field and value
  void validate() const;
};

/// The full config with every default made explicit (what run.json keeps).
nlohmann::json to_json(const ExperimentConfig& config);
/// @throw affmap::Error on a missing "affordance", an unknown key, a wrong type
///        or a bad value, naming the key path
ExperimentConfig experiment_from_json(const nlohmann::json& json);
/// Reads and parses a preset file.
/// @throw affmap::Error naming the file on a read or JSON error, and as above
ExperimentConfig load_experiment(const std::string& path);

}  // namespace affmap::engine::explore
