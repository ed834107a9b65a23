#pragma once
/// @file
/// The SQLite store: every run, sample, classifier state, metric, scene,
/// event and label correction of affmap, in one file (schema: db/schema.sql).
///
/// Threads and connections. A Store is one SQLite connection and is used by
/// one thread at a time. The file is shared through separate Stores:
/// - each run's worker thread opens its own with open() and is the only
///   writer of its run (begin_run() makes this process the run's owner);
/// - the server's I/O threads each open one with open_reader(): they read
///   a consistent snapshot (WAL mode) and never block a writer, and a
///   writer never blocks them;
/// - writers of different runs take turns for the write lock, waiting up
///   to busy_timeout_ms (a commit holds it a few milliseconds).
///
/// Durability. Every write is one transaction, committed with
/// synchronous = FULL: when a call returns, what it wrote survives a crash
/// or a power cut; when it throws, nothing of it is in the file.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/records.h"
#include "db/run_status.h"
#include "db/store_error.h"
#include "db/store_options.h"
#include "engine/cmm/model.h"
#include "engine/core/cloud.h"

namespace affmap::db {

namespace internal {
class Connection;
}

/// What a run needs to continue exactly where its last iteration ended.
struct ResumeState {
  RunInfo run;
  /// The number of the next iteration (completed iterations + 1; the
  /// first iteration is 1).
  std::int64_t next_iteration = 1;
  /// The classifier after the last iteration (last snapshot + the samples
  /// since, learned in order: equal to_json() to the model that was
  /// appended); nullopt when no iteration is stored (build it from the
  /// run's config).
  std::optional<engine::cmm::Model> model;
  /// The run-side state of the last iteration (IterationRecord::state);
  /// null when no iteration is stored.
  nlohmann::json state;
  /// The iteration of the snapshot used, -1 when none; and how many
  /// samples were learned on top of it.
  std::int64_t snapshot_iteration = -1;
  std::size_t replayed_samples = 0;
};

class Store {
 public:
  /// Opens the store for reading and writing, creating the file if absent:
  /// checks the file, runs the forward migrations, sets WAL mode,
  /// synchronous = FULL, foreign keys and the busy timeout, then marks
  /// interrupted the runs left running or paused by a dead process (when
  /// options.mark_interrupted).
  /// @throw affmap::Error on invalid options; StoreError not_a_database,
  ///        future_schema (the file is not modified), read_only, locked,
  ///        cannot_open, full, corrupt
  static std::unique_ptr<Store> open(const std::string& path, const StoreOptions& options = {});

  /// Opens an existing store read-only (the server's I/O threads, the CLI's
  /// list/show/export). Every write method then throws StoreError invalid.
  /// @throw StoreError cannot_open when the file does not exist, and as open()
  static std::unique_ptr<Store> open_reader(const std::string& path,
                                            const StoreOptions& options = {});

  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // ---- runs -------------------------------------------------------------

  /// Adds a run in status `created` (and its "created" event).
  /// @param origin who asks ("cli", "operator:ana", ...)
  /// @throw StoreError invalid on an empty name or a config that is not a
  ///        JSON object
  RunId create_run(const NewRun& run, const std::string& origin);

  /// Makes this process the writer of a run and sets it running: from
  /// created (a start) or interrupted, stopped, failed (a resume), and
  /// from running/paused when the process that owned it is gone. Returns
  /// what the run continues from (see load_resume()).
  /// @throw StoreError not_found; invalid when finished or owned by a live
  ///        process (naming it)
  ResumeState begin_run(RunId id, const std::string& origin);

  /// running → paused, paused → running, running/paused → finished,
  /// stopped, failed (which release the ownership). Records a "status"
  /// event {from, to, reason}.
  /// @throw StoreError invalid on another transition or when this process
  ///        does not own the run; not_found
  void set_status(RunId id, RunStatus status, const std::string& origin,
                  const std::string& reason = "");

  /// Records that the run's process is alive (runs.heartbeat_at = now).
  /// append_iteration() does it too. @throw as set_status()
  void heartbeat(RunId id);

  /// Records an event (an operator command, a warning, ...).
  /// @throw StoreError invalid on an empty origin/kind or a detail that is
  ///        not an object; not_found
  void add_event(RunId id, const Event& event);

  /// Replaces the tags and/or the notes (nullopt: unchanged); an
  /// "annotated" event records it.
  void annotate(RunId id, const std::optional<std::vector<std::string>>& tags,
                const std::optional<std::string>& notes, const std::string& origin);

  /// Renames a run; a "renamed" event records it.
  /// @throw StoreError invalid on an empty name; not_found
  void rename_run(RunId id, const std::string& name, const std::string& origin);

  /// Deletes a run and everything of it.
  /// @throw StoreError invalid when a live process is writing it; not_found
  void delete_run(RunId id);

  // ---- iterations (the run's worker) -------------------------------------

  /// Writes one iteration in one transaction: its row with the run-side
  /// state, the sample, the metrics, the events, the scene (every
  /// scene_every iterations) and a classifier snapshot (at the first
  /// iteration and every snapshot_every iterations), and the heartbeat.
  /// Returns after the commit: the iteration is then durable (acknowledge
  /// it to the user only now).
  /// @param model the classifier after learning record.sample; it must
  ///        hold exactly the run's stored samples plus this one (checked:
  ///        the count, every label, this sample's feature bit for bit), so
  ///        that a resume rebuilds it exactly
  /// @throw StoreError invalid (not running, not the owner, wrong
  ///        iteration number, model not matching, bad metric or state),
  ///        full, locked, io — then nothing of the iteration is written
  IterationAck append_iteration(RunId id, const IterationRecord& record,
                                const engine::cmm::Model& model);

  /// Corrects a sample's label: stores the correction (old label and
  /// source kept in `labels`), sets the sample's label with source
  /// operator, rebuilds the classifier from all the run's samples with
  /// their current labels (cmm::Model::rebuild, in iteration order, the
  /// dimension and options of the run's model) and stores it as a snapshot
  /// at the run's last iteration. One transaction. The run's worker, if the
  /// run is running, must continue with the returned model.
  /// @throw StoreError not_found (sample not of this run), invalid (same
  ///        label, empty who)
  engine::cmm::Model relabel_sample(RunId id, SampleId sample, core::Label label,
                                    const std::string& who, const std::string& reason = "");

  // ---- merging stores --------------------------------------------------------

  /// Copies every run of the store at `source` into this one, each in one
  /// transaction, with new ids: samples, classifier snapshots, metrics,
  /// iteration states, scenes, events and label corrections, bit for bit. A
  /// run left running or paused there arrives interrupted (resumable here).
  /// Each gets an "imported" event naming the source file, the host it last
  /// ran on and its id there. Idempotent: a run imported before (the same
  /// run: its id, name, creation time and first process) is skipped, and
  /// said so; the source is never written.
  /// @throw StoreError as open_reader() for the source (not a store, a newer
  ///        schema...), invalid when it is this store's own file
  /// @param recorded_as the file to record as the source when `source` is a
  ///        local copy of it (empty: `source` itself)
  std::vector<ImportedRun> import_runs(const std::string& source, const std::string& origin,
                                       const std::string& recorded_as = "");

  // ---- reads -----------------------------------------------------------------

  /// All runs, newest first, with their iteration and sample counts. On a
  /// store opened read-only, which cannot mark anything, a run left
  /// `running` by a process that is gone reads `interrupted` (as the next
  /// writer will record it); the same for find_run() and run().
  std::vector<RunInfo> list_runs();
  std::optional<RunInfo> find_run(RunId id);
  /// @throw StoreError not_found naming the id
  RunInfo run(RunId id);
  /// Samples of iterations ≥ from_iteration, in iteration order.
  std::vector<StoredSample> samples(RunId id, std::int64_t from_iteration = 0);
  /// Metrics of iterations ≥ from_iteration, in iteration order, then name.
  std::vector<StoredMetric> metrics(RunId id, std::int64_t from_iteration = 0);
  /// Events with id > after_event_id, oldest first.
  std::vector<StoredEvent> events(RunId id, std::int64_t after_event_id = 0);
  /// Label corrections, oldest first.
  std::vector<LabelCorrection> label_history(RunId id);
  /// The stored scene of an iteration, nullopt when none was kept.
  std::optional<core::Cloud> scene(RunId id, std::int64_t iteration);
  /// The run-side state stored with an iteration.
  /// @throw StoreError not_found
  nlohmann::json iteration_state(RunId id, std::int64_t iteration);
  /// Everything a run needs to continue after its last stored iteration.
  /// @throw StoreError not_found; corrupt when the stored state does not
  ///        rebuild (naming what)
  ResumeState load_resume(RunId id);

  /// PRAGMA integrity_check and foreign_key_check: "ok" or the problems.
  std::string integrity_check();
  /// Runs this open() marked interrupted.
  const std::vector<RunId>& interrupted_at_open() const { return interrupted_; }
  /// Marks interrupted, now, the runs left `running` by a process that is
  /// gone (as open() does), e.g. one killed after this store was opened.
  /// @return the runs it marked
  /// @throw StoreError invalid on a read-only store
  std::vector<RunId> sweep_interrupted();
  const std::string& path() const;
  bool read_only() const { return read_only_; }
  const StoreOptions& options() const { return options_; }

 private:
  Store(std::unique_ptr<internal::Connection> connection, const StoreOptions& options,
        bool read_only);
  void require_writer(const char* what) const;
  void mark_interrupted();
  void require_owner(const RunInfo& run, const char* what) const;
  /// A run as a read-only store shows it (see list_runs()).
  RunInfo as_seen(RunInfo run) const;

  std::unique_ptr<internal::Connection> connection_;
  StoreOptions options_;
  bool read_only_;
  std::vector<RunId> interrupted_;
};

}  // namespace affmap::db
