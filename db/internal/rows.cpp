#include "db/internal/rows.h"

#include "db/internal/connection.h"
#include "db/store_error.h"

namespace affmap::db::internal {
namespace {

constexpr char kSelectRun[] =
    "SELECT id, name, config, status, status_reason, created_at, updated_at, started_at, "
    "finished_at, heartbeat_at, owner, tags, notes, code_version, "
    "(SELECT count(*) FROM iterations i WHERE i.run_id = runs.id), "
    "(SELECT count(*) FROM samples s WHERE s.run_id = runs.id) "
    "FROM runs WHERE id = ?1";

constexpr char kInsertEvent[] =
    "INSERT INTO events (run_id, iteration, at, origin, kind, detail) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6)";

std::optional<std::string> optional_text(const Query& q, int column) {
  if (q.is_null(column)) return std::nullopt;
  return q.text(column);
}

}  // namespace

void throw_not_found(const std::string& what) {
  throw StoreError(StoreErrorKind::not_found, what);
}

void throw_invalid(const std::string& what) { throw StoreError(StoreErrorKind::invalid, what); }

nlohmann::json parse_stored_json(const std::string& text, const std::string& what) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw StoreError(StoreErrorKind::corrupt, what + " is not valid JSON (" + e.what() + ")");
  }
}

std::string dump_json(const nlohmann::json& json, const std::string& what) {
  try {
    return json.dump();
  } catch (const nlohmann::json::exception& e) {
    throw StoreError(StoreErrorKind::invalid, what + " cannot be stored (" + e.what() + ")");
  }
}

std::optional<RunInfo> read_run(Connection& c, RunId id) {
  Query q(c, kSelectRun, "reading run " + std::to_string(id));
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  RunInfo r;
  r.id = q.integer(0);
  r.name = q.text(1);
  const std::string what = "run " + std::to_string(id);
  r.config = parse_stored_json(q.text(2), what + " config");
  try {
    r.status = parse_run_status(q.text(3));
  } catch (const Error& e) {
    throw StoreError(StoreErrorKind::corrupt, what + ": " + e.what());
  }
  r.status_reason = q.text(4);
  r.created_at = q.text(5);
  r.updated_at = q.text(6);
  r.started_at = optional_text(q, 7);
  r.finished_at = optional_text(q, 8);
  r.heartbeat_at = optional_text(q, 9);
  r.owner = optional_text(q, 10);
  for (const auto& tag : parse_stored_json(q.text(11), what + " tags")) {
    if (tag.is_string()) r.tags.push_back(tag.get<std::string>());
  }
  r.notes = q.text(12);
  r.code_version = q.text(13);
  r.iteration_count = q.integer(14);
  r.sample_count = q.integer(15);
  return r;
}

RunInfo require_run(Connection& c, RunId id) {
  auto run = read_run(c, id);
  if (!run) throw_not_found("no run " + std::to_string(id) + " in " + c.path());
  return *run;
}

void insert_event(Connection& c, RunId id, const Event& event, const std::string& at) {
  if (event.origin.empty()) throw_invalid("an event needs an origin (who did it)");
  if (event.kind.empty()) throw_invalid("an event needs a kind");
  if (!event.detail.is_object()) {
    throw_invalid("event detail must be a JSON object, got " + event.detail.dump());
  }
  Query q(c, kInsertEvent, "recording event \"" + event.kind + "\" of run " + std::to_string(id));
  q.bind(1, id);
  if (event.iteration) {
    q.bind(2, *event.iteration);
  } else {
    q.bind_null(2);
  }
  q.bind(3, at).bind(4, event.origin).bind(5, event.kind).bind(6, event.detail.dump());
  q.run();
}

}  // namespace affmap::db::internal
