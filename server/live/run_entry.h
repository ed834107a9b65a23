#pragma once
/// @file
/// What the run manager's registry knows of one run without opening it (its
/// record, the affordance it explores, its last metrics, its latest maps),
/// and the JSON summary of GET /api/runs built from it (docs/api.md).
/// Not for use outside server/live.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "db/records.h"
#include "server/live/map_frame.h"

namespace affmap::server::live {

struct RunEntry {
  db::RunInfo info;  // config cleared: it is kept parsed below
  nlohmann::json experiment;
  std::string affordance, primitive, detector, robot;
  std::int64_t iterations = 0;
  std::map<std::string, std::optional<double>> metrics;  // of the last iteration
  std::shared_ptr<const MapSource> maps;
  nlohmann::json last_action = nullptr;
  std::int64_t last_event = 0;
  bool bootstrapping = false;
  /// What the affordances map merges: [{"name", "colour"}], requirements first.
  nlohmann::json affordances = nlohmann::json::array();
  /// No map could be rebuilt from the stored scenes (tried once).
  bool maps_unavailable = false;
  /// An operation on the idle run is under way (relabel): start/resume wait.
  bool busy = false;

  /// The entry of a stored run's record: `info` (its config moved out and
  /// read into the fields above; a record without an experiment leaves them
  /// empty). Metrics, events and maps are the caller's to fill.
  static RunEntry of_record(db::RunInfo info);
};

/// What a summary says of a run's live state, read by the run manager under
/// the run's own lock.
struct LiveStatus {
  bool live = false;
  /// Shown instead of the stored status (e.g. "awaiting_label"); empty: the stored one.
  std::string status;
  nlohmann::json pending = nullptr;   // "pause", "stop" or null
  nlohmann::json awaiting = nullptr;  // {"iteration", "action"} or null
};

/// A run of GET /api/runs.
nlohmann::json run_summary(const RunEntry& entry, const LiveStatus& live);

/// [{"name", "colour"}] of the affordances map of a stored run config:
/// the required affordances, then the run's own.
nlohmann::json affordance_layers(const nlohmann::json& stored);

/// A metric's value as JSON: null when the metric had none.
inline nlohmann::json metric_value(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}

}  // namespace affmap::server::live
