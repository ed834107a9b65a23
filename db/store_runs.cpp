// Store: the life of runs (create, begin, status, heartbeat, events, tags, delete).

#include <utility>

#include "db/internal/connection.h"
#include "db/internal/process.h"
#include "db/internal/rows.h"
#include "db/store.h"

namespace affmap::db {
namespace {

using internal::Query;
using internal::Transaction;

constexpr char kInsertRun[] =
    "INSERT INTO runs (name, config, status, created_at, updated_at, tags, notes, code_version) "
    "VALUES (?1, ?2, 'created', ?3, ?3, ?4, ?5, ?6)";
constexpr char kBegin[] =
    "UPDATE runs SET status = 'running', status_reason = '', owner = ?2, heartbeat_at = ?3, "
    "updated_at = ?3, started_at = coalesce(started_at, ?3), finished_at = NULL WHERE id = ?1";
constexpr char kSetStatus[] =
    "UPDATE runs SET status = ?2, status_reason = ?3, updated_at = ?4, "
    "owner = CASE WHEN ?2 IN ('running', 'paused') THEN owner ELSE NULL END, "
    "finished_at = CASE WHEN ?2 IN ('finished', 'stopped', 'failed') THEN ?4 ELSE NULL END "
    "WHERE id = ?1";
constexpr char kHeartbeat[] = "UPDATE runs SET heartbeat_at = ?2 WHERE id = ?1";
constexpr char kSetTags[] = "UPDATE runs SET tags = ?2, updated_at = ?3 WHERE id = ?1";
constexpr char kSetNotes[] = "UPDATE runs SET notes = ?2, updated_at = ?3 WHERE id = ?1";
constexpr char kRename[] = "UPDATE runs SET name = ?2, updated_at = ?3 WHERE id = ?1";
constexpr char kDeleteRun[] = "DELETE FROM runs WHERE id = ?1";
constexpr char kRunIds[] = "SELECT id FROM runs ORDER BY id DESC";

std::string tags_json(const std::vector<std::string>& tags) {
  return internal::dump_json(nlohmann::json(tags), "tags");
}

std::string run_name(RunId id) { return "run " + std::to_string(id); }

}  // namespace

RunId Store::create_run(const NewRun& run, const std::string& origin) {
  require_writer("create a run");
  if (run.name.empty()) internal::throw_invalid("a run needs a name");
  if (!run.config.is_object()) {
    internal::throw_invalid("run \"" + run.name + "\": config must be a JSON object");
  }
  Transaction tx(*connection_, "creating run \"" + run.name + "\"");
  const std::string now = internal::utc_now();
  {
    Query q(*connection_, kInsertRun, "creating run \"" + run.name + "\"");
    q.bind(1, run.name).bind(2, internal::dump_json(run.config, "run config")).bind(3, now);
    q.bind(4, tags_json(run.tags)).bind(5, run.notes).bind(6, run.code_version);
    q.run();
  }
  const RunId id = connection_->last_insert_id();
  internal::insert_event(*connection_, id, {origin, "created", {{"name", run.name}}, std::nullopt},
                         now);
  tx.commit();
  return id;
}

ResumeState Store::begin_run(RunId id, const std::string& origin) {
  require_writer("begin a run");
  {
    Transaction tx(*connection_, "beginning " + run_name(id));
    const RunInfo run = internal::require_run(*connection_, id);
    const bool live = run.status == RunStatus::running || run.status == RunStatus::paused;
    if (live && run.owner && internal::process_alive(*run.owner) &&
        *run.owner != internal::this_process_token()) {
      internal::throw_invalid(run_name(id) + " is " + std::string(to_string(run.status)) +
                              " in another live process (" + *run.owner + "): stop it there first");
    }
    if (live && run.owner == internal::this_process_token()) {
      internal::throw_invalid(run_name(id) + " is already " + std::string(to_string(run.status)) +
                              " in this process");
    }
    if (!live && !can_begin(run.status)) {
      internal::throw_invalid(run_name(id) + " is " + std::string(to_string(run.status)) +
                              " and cannot be started again");
    }
    const std::string now = internal::utc_now();
    Query q(*connection_, kBegin, "beginning " + run_name(id));
    q.bind(1, id).bind(2, internal::this_process_token()).bind(3, now);
    q.run();
    const char* kind = run.status == RunStatus::created ? "started" : "resumed";
    internal::insert_event(*connection_, id,
                           {origin, kind,
                            {{"from", to_string(run.status)},
                             {"iterations_done", run.iteration_count},
                             {"process", internal::this_process_token()}},
                            std::nullopt},
                           now);
    tx.commit();
  }
  return load_resume(id);
}

void Store::set_status(RunId id, RunStatus status, const std::string& origin,
                       const std::string& reason) {
  require_writer("change a run's status");
  Transaction tx(*connection_, "setting " + run_name(id) + " " + std::string(to_string(status)));
  const RunInfo run = internal::require_run(*connection_, id);
  if (!can_set(run.status, status)) {
    internal::throw_invalid("cannot set " + run_name(id) + " " + std::string(to_string(status)) +
                            ": it is " + std::string(to_string(run.status)));
  }
  require_owner(run, "change the status of");
  const std::string now = internal::utc_now();
  {
    Query q(*connection_, kSetStatus, "setting the status of " + run_name(id));
    q.bind(1, id).bind(2, to_string(status)).bind(3, reason).bind(4, now);
    q.run();
  }
  internal::insert_event(
      *connection_, id,
      {origin, "status", {{"from", to_string(run.status)}, {"to", to_string(status)}, {"reason", reason}},
       std::nullopt},
      now);
  tx.commit();
}

void Store::heartbeat(RunId id) {
  require_writer("record a heartbeat");
  Transaction tx(*connection_, "recording the heartbeat of " + run_name(id));
  require_owner(internal::require_run(*connection_, id), "record a heartbeat of");
  Query q(*connection_, kHeartbeat, "recording the heartbeat of " + run_name(id));
  q.bind(1, id).bind(2, internal::utc_now());
  q.run();
  tx.commit();
}

void Store::add_event(RunId id, const Event& event) {
  require_writer("record an event");
  Transaction tx(*connection_, "recording an event of " + run_name(id));
  internal::require_run(*connection_, id);
  internal::insert_event(*connection_, id, event, internal::utc_now());
  tx.commit();
}

void Store::annotate(RunId id, const std::optional<std::vector<std::string>>& tags,
                     const std::optional<std::string>& notes, const std::string& origin) {
  require_writer("annotate a run");
  Transaction tx(*connection_, "annotating " + run_name(id));
  internal::require_run(*connection_, id);
  const std::string now = internal::utc_now();
  nlohmann::json detail = nlohmann::json::object();
  if (tags) {
    Query q(*connection_, kSetTags, "setting the tags of " + run_name(id));
    q.bind(1, id).bind(2, tags_json(*tags)).bind(3, now);
    q.run();
    detail["tags"] = *tags;
  }
  if (notes) {
    Query q(*connection_, kSetNotes, "setting the notes of " + run_name(id));
    q.bind(1, id).bind(2, *notes).bind(3, now);
    q.run();
    detail["notes"] = *notes;
  }
  internal::insert_event(*connection_, id, {origin, "annotated", detail, std::nullopt}, now);
  tx.commit();
}

void Store::rename_run(RunId id, const std::string& name, const std::string& origin) {
  require_writer("rename a run");
  if (name.empty()) internal::throw_invalid("a run needs a name");
  Transaction tx(*connection_, "renaming " + run_name(id));
  const RunInfo run = internal::require_run(*connection_, id);
  const std::string now = internal::utc_now();
  {
    Query q(*connection_, kRename, "renaming " + run_name(id));
    q.bind(1, id).bind(2, name).bind(3, now);
    q.run();
  }
  internal::insert_event(*connection_, id,
                         {origin, "renamed", {{"from", run.name}, {"to", name}}, std::nullopt}, now);
  tx.commit();
}

void Store::delete_run(RunId id) {
  require_writer("delete a run");
  Transaction tx(*connection_, "deleting " + run_name(id));
  const RunInfo run = internal::require_run(*connection_, id);
  if ((run.status == RunStatus::running || run.status == RunStatus::paused) && run.owner &&
      internal::process_alive(*run.owner)) {
    internal::throw_invalid("cannot delete " + run_name(id) + ": it is " +
                            std::string(to_string(run.status)) + " in process " + *run.owner +
                            "; stop it first");
  }
  Query q(*connection_, kDeleteRun, "deleting " + run_name(id));
  q.bind(1, id);
  q.run();
  tx.commit();
}

std::vector<RunInfo> Store::list_runs() {
  internal::ReadTransaction read(*connection_, "listing runs");
  std::vector<RunId> ids;
  {
    Query q(*connection_, kRunIds, "listing runs");
    while (q.step()) ids.push_back(q.integer(0));
  }
  std::vector<RunInfo> runs;
  for (RunId id : ids) {
    if (auto run = internal::read_run(*connection_, id)) runs.push_back(as_seen(std::move(*run)));
  }
  return runs;
}

std::optional<RunInfo> Store::find_run(RunId id) {
  std::optional<RunInfo> run = internal::read_run(*connection_, id);
  if (run) run = as_seen(std::move(*run));
  return run;
}

RunInfo Store::run(RunId id) { return as_seen(internal::require_run(*connection_, id)); }

RunInfo Store::as_seen(RunInfo run) const {
  if (!read_only_ || run.status != RunStatus::running) return run;
  if (run.owner && internal::process_alive(*run.owner)) return run;
  run.status = RunStatus::interrupted;
  run.status_reason = "its process (" + run.owner.value_or("unknown") +
                      ") stopped without closing it (not yet recorded: the store is open read-only)";
  return run;
}

}  // namespace affmap::db
