#pragma once
/// @file
/// One replication run to completion into a folder, as `affmap run` and
/// `affmap experiment` do it.

#include <optional>
#include <string>
#include <vector>

#include "engine/explore/experiment_config.h"
#include "server/robot_factory.h"

namespace affmap::server {

struct ReplicationResult {
  std::string dir;
  std::string status;  ///< "finished" or "failed"
  std::string error;
  std::int64_t iterations = 0;
  /// Balanced accuracy per iteration (nullopt where undefined).
  std::vector<std::optional<double>> balanced_accuracy;
  /// On the held-out scenes after the last iteration (replay holdout).
  std::optional<double> holdout_balanced_accuracy;
};

struct HeadlessOptions {
  /// Progress on stderr as plain lines even on a terminal (parallel runs).
  bool plain_progress = false;
  /// Draw the plots (needs python3-matplotlib).
  bool plots = true;
};

/// Builds the run, runs config.iterations interactions, writes metrics.csv,
/// samples.csv, run.json, the maps and the plot into `dir`.
/// A run that fails leaves run.json with status "failed" and the error, and
/// returns it (it does not throw for errors of the run itself).
/// @throw affmap::Error when the run cannot be built (bad config, missing
///        files) or its folder cannot be written
ReplicationResult run_to_folder(const engine::explore::ExperimentConfig& config,
                                const RobotChoice& robot, const std::string& config_dir,
                                const std::string& dir, const HeadlessOptions& options);

}  // namespace affmap::server
