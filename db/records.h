#pragma once
/// @file
/// What the store keeps, as plain values: the arguments and results of the
/// Store API.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/run_status.h"
#include "engine/core/action.h"
#include "engine/core/cloud.h"
#include "engine/core/sample.h"

namespace affmap::db {

using RunId = std::int64_t;
using SampleId = std::int64_t;

/// A run to create.
struct NewRun {
  std::string name;
  /// The run's whole configuration (a JSON object), kept verbatim.
  nlohmann::json config = nlohmann::json::object();
  std::vector<std::string> tags;
  std::string notes;
  /// affmap version and commit of the program creating it.
  std::string code_version;
};

/// A row of runs, with counts.
struct RunInfo {
  RunId id = 0;
  std::string name;
  nlohmann::json config;
  RunStatus status = RunStatus::created;
  std::string status_reason;
  std::string created_at, updated_at;
  std::optional<std::string> started_at, finished_at, heartbeat_at, owner;
  std::vector<std::string> tags;
  std::string notes;
  std::string code_version;
  /// Completed iterations (= the last iteration's number; iterations are
  /// numbered from 1).
  std::int64_t iteration_count = 0;
  std::int64_t sample_count = 0;
};

/// The labelled interaction of one iteration.
struct SampleRecord {
  /// feature, label and label source; sample.iteration is ignored (the
  /// iteration's number is used).
  core::Sample sample;
  core::Action action;
  core::Outcome outcome;
  /// Detector-specific evidence (a JSON object; null is stored as {}).
  nlohmann::json details = nlohmann::json::object();
};

/// A stored sample: the record plus its ids.
struct StoredSample {
  SampleId id = 0;
  std::int64_t iteration = 0;
  SampleRecord record;
  std::string created_at;
};

struct Metric {
  std::string name;
  /// nullopt: undefined at this iteration (stored as NULL).
  std::optional<double> value;
};

struct StoredMetric {
  std::int64_t iteration = 0;
  Metric metric;
};

struct Event {
  /// Who: "run", "store", "cli", "operator:<name>", ...
  std::string origin;
  /// What: "created", "status", "resumed", "relabel", "command", ...
  std::string kind;
  /// A JSON object.
  nlohmann::json detail = nlohmann::json::object();
  std::optional<std::int64_t> iteration;
};

struct StoredEvent {
  std::int64_t id = 0;
  std::string at;
  Event event;
};

/// What Store::import_runs() did with one run of the other store.
struct ImportedRun {
  RunId source_id = 0;
  std::string name;
  std::int64_t iterations = 0;
  /// Its id in this store when it was imported now.
  std::optional<RunId> id;
  /// Its id in this store when it had been imported before (then skipped).
  std::optional<RunId> already;
  /// Iterations of that earlier import (fewer than `iterations`: the source
  /// went on since; delete the earlier one to import it again).
  std::int64_t already_iterations = 0;
};

/// One label correction.
struct LabelCorrection {
  std::int64_t id = 0;
  SampleId sample_id = 0;
  std::int64_t sample_iteration = 0;
  core::Label old_label = core::Label::no_effect;
  core::Label new_label = core::Label::no_effect;
  core::LabelSource old_source = core::LabelSource::detector;
  std::string who, reason, at;
  std::int64_t at_iteration = 0;
};

/// Everything one iteration adds, written in one transaction.
struct IterationRecord {
  /// Must be the run's iteration_count + 1: iterations are numbered from 1,
  /// as the explorer numbers its interactions (Interaction::iteration).
  std::int64_t iteration = 0;
  /// The sample the model learned at this iteration; nullopt when the
  /// action could not be executed and nothing was learned.
  std::optional<SampleRecord> sample;
  std::vector<Metric> metrics;
  /// The run's own state after the iteration (a JSON object): what it needs
  /// besides the classifier to continue exactly (exploration generator,
  /// counters, robot-side state). Returned by load_resume().
  nlohmann::json state = nlohmann::json::object();
  /// The observed cloud; kept downsampled every scene_every iterations.
  std::optional<core::Cloud> scene;
  /// Events of this iteration (their iteration field is set to it).
  std::vector<Event> events;
};

/// What append_iteration() acknowledges, after the commit.
struct IterationAck {
  std::int64_t iteration = 0;
  bool snapshot_written = false;
  bool scene_written = false;
  std::string committed_at;
};

}  // namespace affmap::db
