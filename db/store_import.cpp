// Store::import_runs: runs of another store copied in, row for row.

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "db/internal/connection.h"
#include "db/internal/process.h"
#include "db/internal/rows.h"
#include "db/store.h"
#include "db/store_error.h"

namespace affmap::db {
namespace {

using internal::Connection;
using internal::Query;
using internal::Transaction;
namespace fs = std::filesystem;

constexpr char kAttach[] = "ATTACH DATABASE ?1 AS source";
constexpr char kDetach[] = "DETACH DATABASE source";
constexpr char kAlready[] =
    "SELECT run_id FROM events WHERE kind = 'imported' AND json_extract(detail, '$.key') = ?1 "
    "ORDER BY id LIMIT 1";

// ?1 the source's run id, ?2 the new one. Every column but the ids, in the
// source's order, so that the copy reads back as the original.
constexpr char kRun[] =
    "INSERT INTO runs (name, config, status, status_reason, created_at, updated_at, started_at, finished_at, "
    "heartbeat_at, owner, tags, notes, code_version) "
    "SELECT name, config, CASE WHEN status IN ('running', 'paused') THEN 'interrupted' ELSE status END, "
    "CASE WHEN status IN ('running', 'paused') THEN 'imported while ' || status ELSE status_reason END, "
    "created_at, updated_at, started_at, finished_at, heartbeat_at, NULL, tags, notes, code_version "
    "FROM source.runs WHERE id = ?1";
constexpr char kIterations[] =
    "INSERT INTO iterations (run_id, iteration, committed_at, state, state_size) "
    "SELECT ?2, iteration, committed_at, state, state_size FROM source.iterations WHERE run_id = ?1 "
    "ORDER BY iteration";
constexpr char kSamples[] =
    "INSERT INTO samples (run_id, iteration, feature, dimension, label, label_source, primitive, target_x, "
    "target_y, target_z, normal_x, normal_y, normal_z, arm, segment_id, outcome_status, outcome_reason, "
    "outcome_arm, gripper_opening, duration, details, created_at) "
    "SELECT ?2, iteration, feature, dimension, label, label_source, primitive, target_x, target_y, target_z, "
    "normal_x, normal_y, normal_z, arm, segment_id, outcome_status, outcome_reason, outcome_arm, "
    "gripper_opening, duration, details, created_at FROM source.samples WHERE run_id = ?1 ORDER BY iteration";
constexpr char kSnapshots[] =
    "INSERT INTO snapshots (run_id, iteration, reason, sample_count, state, size, created_at) "
    "SELECT ?2, iteration, reason, sample_count, state, size, created_at FROM source.snapshots "
    "WHERE run_id = ?1 ORDER BY id";
constexpr char kMetrics[] =
    "INSERT INTO metrics (run_id, iteration, name, value) "
    "SELECT ?2, iteration, name, value FROM source.metrics WHERE run_id = ?1 ORDER BY id";
constexpr char kScenes[] =
    "INSERT INTO scenes (run_id, iteration, frame_id, point_stride, point_count, points, size) "
    "SELECT ?2, iteration, frame_id, point_stride, point_count, points, size FROM source.scenes "
    "WHERE run_id = ?1 ORDER BY iteration";
constexpr char kEvents[] =
    "INSERT INTO events (run_id, iteration, at, origin, kind, detail) "
    "SELECT ?2, iteration, at, origin, kind, detail FROM source.events WHERE run_id = ?1 ORDER BY id";
// A correction names its sample by id: the copy's sample of the same iteration.
constexpr char kLabels[] =
    "INSERT INTO labels (run_id, sample_id, old_label, new_label, old_source, who, reason, at, at_iteration) "
    "SELECT ?2, (SELECT m.id FROM main.samples m WHERE m.run_id = ?2 AND m.iteration = s.iteration), "
    "l.old_label, l.new_label, l.old_source, l.who, l.reason, l.at, l.at_iteration "
    "FROM source.labels l JOIN source.samples s ON s.id = l.sample_id WHERE l.run_id = ?1 ORDER BY l.id";

/// "host:pid:start" → "host".
std::string host_of(const std::string& process) {
  const auto last = process.rfind(':');
  if (last == std::string::npos || last == 0) return "";
  const auto middle = process.rfind(':', last - 1);
  return middle == std::string::npos ? "" : process.substr(0, middle);
}

struct SourceRun {
  RunInfo info;
  std::string key;   // what makes it the same run wherever its file went
  std::string host;  // where it last ran ("" when never)
};

/// Detaches the source however the import ends.
class Attached {
 public:
  Attached(Connection& c, const std::string& file) : c_(c) {
    Query(c_, kAttach, "attaching " + file).bind(1, file).run();
  }
  ~Attached() {
    try {
      c_.exec(kDetach, "detaching the imported store");
    } catch (...) {
    }
  }
  Attached(const Attached&) = delete;
  Attached& operator=(const Attached&) = delete;

 private:
  Connection& c_;
};

}  // namespace

std::vector<ImportedRun> Store::import_runs(const std::string& source, const std::string& origin,
                                            const std::string& recorded_as) {
  require_writer("import runs");
  const std::string file = fs::absolute(source).lexically_normal().string();
  std::error_code ec;
  if (fs::exists(file, ec) && fs::equivalent(file, path(), ec)) {
    throw StoreError(StoreErrorKind::invalid, file + ": that is this store itself: nothing to import");
  }
  // Read as a store first: a file that is not one, or of a newer schema, is
  // refused with the reader's own words before anything is written here.
  std::vector<SourceRun> runs;
  {
    const std::unique_ptr<Store> other = Store::open_reader(file, options_);
    std::vector<RunInfo> listed = other->list_runs();
    std::sort(listed.begin(), listed.end(), [](const RunInfo& a, const RunInfo& b) { return a.id < b.id; });
    for (const RunInfo& r : listed) {
      SourceRun s;
      s.info = r;
      std::string first;
      for (const StoredEvent& e : other->events(r.id)) {
        if (e.event.kind != "started" && e.event.kind != "resumed") continue;
        const nlohmann::json& d = e.event.detail;
        const std::string process = d.contains("process") && d["process"].is_string() ? d["process"].get<std::string>() : "";
        if (first.empty()) first = process;
        if (!process.empty()) s.host = host_of(process);
      }
      s.key = r.created_at + "|" + std::to_string(r.id) + "|" + r.name + "|" + first;
      runs.push_back(std::move(s));
    }
  }
  std::vector<ImportedRun> out;
  Attached attached(*connection_, file);
  for (const SourceRun& s : runs) {
    ImportedRun result;
    result.source_id = s.info.id;
    result.name = s.info.name;
    result.iterations = s.info.iteration_count;
    {
      Query q(*connection_, kAlready, "looking for an earlier import of run " + std::to_string(s.info.id));
      q.bind(1, s.key);
      if (q.step()) result.already = q.integer(0);
    }
    if (result.already) {
      result.already_iterations = internal::require_run(*connection_, *result.already).iteration_count;
      out.push_back(result);
      continue;
    }
    const std::string doing = "importing run " + std::to_string(s.info.id) + " of " + file;
    Transaction tx(*connection_, doing);
    Query(*connection_, kRun, doing).bind(1, s.info.id).run();
    const RunId id = connection_->last_insert_id();
    for (const char* sql : {kIterations, kSamples, kSnapshots, kMetrics, kScenes, kEvents, kLabels}) {
      Query(*connection_, sql, doing).bind(1, s.info.id).bind(2, id).run();
    }
    Event imported;
    imported.origin = origin;
    imported.kind = "imported";
    imported.detail = {{"source_file", recorded_as.empty() ? file : fs::absolute(recorded_as).lexically_normal().string()},
                       {"source_host", s.host},
                       {"source_run_id", s.info.id},
                       {"iterations", s.info.iteration_count},
                       {"key", s.key}};
    internal::insert_event(*connection_, id, imported, internal::utc_now());
    tx.commit();
    result.id = id;
    out.push_back(result);
  }
  return out;
}

}  // namespace affmap::db
