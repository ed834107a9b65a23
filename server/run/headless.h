#pragma once
/// @file
/// One replication run to completion into a folder (and, with a store, into
/// its database), as `affmap run`, `affmap runs resume` and `affmap
/// experiment` do it.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "db/records.h"
#include "db/store.h"
#include "engine/explore/experiment_config.h"
#include "server/run/robot_factory.h"

namespace affmap::server {

struct ReplicationResult {
  std::string dir;
  std::string status;  ///< "finished", "failed" or "stopped" (HeadlessOptions::stop_requested)
  std::string error;
  std::int64_t iterations = 0;
  /// Balanced accuracy per iteration run in this call (nullopt where undefined).
  std::vector<std::optional<double>> balanced_accuracy;
  /// Per iteration run in this call: the object acted on (simulator; empty
  /// when the action was not executed, or without objects).
  std::vector<std::string> target_objects;
  /// Interactions whose sample's label and target's ground truth were both
  /// known, and those where they agreed: how far the detector's labels are
  /// from the truth the metrics use.
  std::int64_t labels_with_truth = 0, labels_agreeing = 0;
  /// On the held-out scenes after the last iteration (replay holdout).
  std::optional<double> holdout_balanced_accuracy;
  /// The run's id in the store, when one was used.
  std::optional<db::RunId> run_id;
};

class OpenedRun;

/// Makes a listener for an opened run (null: none), e.g. maps for RViz when
/// it drives a robot over ROS.
using ListenerFactory = std::function<std::unique_ptr<RunListener>(const OpenedRun&)>;

struct HeadlessOptions {
  /// Progress on stderr as plain lines even on a terminal (parallel runs).
  bool plain_progress = false;
  /// Draw the plots (needs python3-matplotlib).
  bool plots = true;
  /// The store to record the run in (empty: files only). Every iteration is
  /// committed before the next action starts.
  std::string db_path;
  std::vector<std::string> tags;
  /// The caller's listeners, heard after the store's and before the files'.
  std::vector<ListenerFactory> listeners;
  /// Asked before each iteration (e.g. set by SIGTERM): when it says true,
  /// the run stops there with status "stopped" (resumable; nothing
  /// committed is lost).
  std::function<bool()> stop_requested;
};

/// Builds the run, runs config.iterations interactions, writes metrics.csv,
/// samples.csv, run.json, the maps and the plot into `dir` (and the store).
/// A run that fails leaves run.json with status "failed" and the error, and
/// returns it (it does not throw for errors of the run itself).
/// @throw affmap::Error when the run cannot be built (bad config, missing
///        files) or its folder or store cannot be written
ReplicationResult run_to_folder(const engine::explore::ExperimentConfig& config,
                                const RobotChoice& robot, const std::string& config_dir,
                                const std::string& dir, const HeadlessOptions& options);

/// Continues a stored run from its last durable iteration — classifier,
/// exploration generator, counters and robot state restored — up to
/// `iterations` in all (0: the run's own count). Files go to `dir`
/// (appended to when they exist); an empty `dir` means the folder the run
/// was started with (`affmap run --out`), or run-ID in the working folder
/// for a run that had none (one the server made). The result's `dir` says
/// which.
/// @throw affmap::Error / db::StoreError when the run cannot be resumed
///        (finished, owned by a live process, unknown id...)
ReplicationResult resume_run(const std::string& db_path, db::RunId id, std::int64_t iterations,
                             const std::string& dir, const HeadlessOptions& options);

/// The result of a stored run over all its iterations, however many
/// processes ran them (a run resumed after a kill included): the same
/// figures, bit for bit, as run_to_folder() returned for a run made in one
/// go. status is the store's: "finished", "failed", or another word
/// (running, stopped, interrupted...) for a run that is not done.
/// @throw db::StoreError not_found
ReplicationResult stored_result(db::Store& store, db::RunId id, const std::string& dir);

}  // namespace affmap::server
