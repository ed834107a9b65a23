#pragma once
/// @file
/// The one place a run is opened, new or stored: built from its config,
/// recorded in the store or restored from it, and given its listeners in the
/// one right order. `affmap run`, `affmap runs resume`, `affmap experiment`
/// and the server's worker all open their runs here.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/store.h"
#include "engine/explore/experiment_config.h"
#include "server/run/robot_factory.h"
#include "server/run/run_builder.h"

namespace affmap::server {

class StoreListener;

/// What the store keeps of a new run besides its config.
struct NewRunRecord {
  std::string name;
  std::vector<std::string> tags;
  std::string notes;
  std::string code_version;
  /// The folder of the run's files (a headless run's), kept in the stored
  /// config as "files" so that a resume appends there; empty: none.
  std::string files;
};

struct StoredRunOpening {
  /// Take the run (db::Store::begin_run) as this origin after it is built;
  /// nullopt: read where it stands (the caller took it, or only looks).
  std::optional<std::string> begin_as;
  /// Iterations in all (0: the run's own count).
  std::int64_t iterations = 0;
  /// Restore the robot's state too (a run that goes on); false for one
  /// rebuilt only to be looked at (its maps), whose robot never acts.
  bool restore_robot = true;
};

class OpenedRun {
 public:
  OpenedRun(OpenedRun&&) noexcept;
  OpenedRun& operator=(OpenedRun&&) noexcept;
  ~OpenedRun();

  Run& run() { return *built_.run; }
  const Run& run() const { return *built_.run; }
  const engine::explore::ExperimentConfig& config() const { return config_; }
  const RobotChoice& robot() const { return robot_; }
  /// The required affordances' models (lift: push's).
  const std::vector<engine::explore::Requirement>& requirements() const { return requirements_; }
  /// The run's id in the store; nullopt for a run kept in files only.
  std::optional<db::RunId> id() const { return id_; }
  /// The first iteration still to run (1 for a new run).
  std::int64_t next_iteration() const { return next_iteration_; }
  /// What was built (robot description, seeds), for run.json.
  const nlohmann::json& description() const { return built_.description; }
  /// The stored record's config (stored_run_config() and what the server
  /// adds, e.g. "required_colours"); null for a run kept in files only.
  const nlohmann::json& stored_config() const { return stored_config_; }
  /// Held-out recorded scenes (replay holdout), handed over once.
  std::vector<HeldOutScene> take_held_out() { return std::move(built_.held_out); }

  /// Attaches the run's listeners in the one right order: first the store's
  /// (every iteration is durable before anything else hears of it — the
  /// dashboard, RViz, files), then `listeners` in the order given. Null
  /// entries are skipped. Call it once.
  /// @param store the connection to write the run's iterations with (the
  ///        one it was opened with, or another writer on the same file);
  ///        null for a run kept in files only
  void listen(db::Store* store, const std::vector<RunListener*>& listeners);

 private:
  friend OpenedRun open_new_run(const engine::explore::ExperimentConfig&, const RobotChoice&,
                                std::vector<engine::explore::Requirement>, db::Store*,
                                const NewRunRecord&, const std::string&);
  friend OpenedRun open_stored_run(db::Store&, db::RunId, const StoredRunOpening&);
  OpenedRun() = default;

  engine::explore::ExperimentConfig config_;
  RobotChoice robot_;
  std::vector<engine::explore::Requirement> requirements_;
  BuiltRun built_;
  std::optional<db::RunId> id_;
  std::int64_t next_iteration_ = 1;
  nlohmann::json stored_config_;
  std::unique_ptr<StoreListener> durable_;
  bool listening_ = false;
};

/// A new run. With a store it is recorded there (its config with the
/// required models themselves, so that a resume depends on no other file)
/// and begun by `who`; the run is built first, so that a config the robot
/// or perception rejects leaves nothing in the store.
/// @throw affmap::Error when the run cannot be built; db::StoreError
OpenedRun open_new_run(const engine::explore::ExperimentConfig& config, const RobotChoice& robot,
                       std::vector<engine::explore::Requirement> requirements, db::Store* store,
                       const NewRunRecord& record, const std::string& who);


/// A stored run at its last durable iteration: rebuilt from its stored
/// config, classifier, exploration generator, counters and (as asked) robot
/// state restored, so that it goes on exactly as if never interrupted.
/// @throw affmap::Error / db::StoreError when it cannot be (unknown id,
///        config not readable, finished or owned by a live process when
///        begun...), naming the run
OpenedRun open_stored_run(db::Store& store, db::RunId id, const StoredRunOpening& how);

}  // namespace affmap::server
