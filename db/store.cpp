#include "db/store.h"

#include <unistd.h>

#include <filesystem>
#include <utility>

#include "db/internal/connection.h"
#include "db/internal/migrations.h"
#include "db/internal/process.h"
#include "db/internal/rows.h"

namespace affmap::db {
namespace {

using internal::Connection;

constexpr char kLiveRuns[] =
    "SELECT id, owner FROM runs WHERE status IN ('running', 'paused') ORDER BY id";
constexpr char kInterrupt[] =
    "UPDATE runs SET status = 'interrupted', status_reason = ?2, owner = NULL, updated_at = ?3 "
    "WHERE id = ?1 AND status IN ('running', 'paused')";

void configure(Connection& c, const StoreOptions& options, bool read_only) {
  c.set_busy_timeout(options.busy_timeout_ms);
  c.exec("PRAGMA foreign_keys = ON", "turning foreign keys on");
  if (read_only) {
    c.exec("PRAGMA query_only = ON", "making the connection read-only");
    return;
  }
  // WAL: readers and the writer do not block each other; FULL: a commit
  // is on the disk (the WAL fsynced) when COMMIT returns.
  const std::string mode = c.query_text("PRAGMA journal_mode = WAL", "switching to WAL mode");
  if (mode != "wal") {
    throw StoreError(StoreErrorKind::cannot_open,
                     c.path() + ": WAL mode is not available on this file system (journal mode " +
                         mode + "): put the store on a local disk");
  }
  c.exec("PRAGMA synchronous = FULL", "setting synchronous = FULL");
  if (options.max_page_count > 0) {
    c.exec("PRAGMA max_page_count = " + std::to_string(options.max_page_count),
           "setting max_page_count");
  }
}

/// A read-only connection with the file's schema checked; for a file in a
/// folder no one can write (an archive) and without a -wal file, an
/// immutable one (WAL readers otherwise need to create the -shm file).
std::unique_ptr<Connection> open_checked_reader(const std::string& path, const StoreOptions& options,
                                                int* version) {
  auto c = std::make_unique<Connection>(path, Connection::Mode::read_only);
  c->set_busy_timeout(options.busy_timeout_ms);
  try {
    *version = internal::check_schema(*c, internal::migrations());
    return c;
  } catch (const StoreError& e) {
    const std::string folder = std::filesystem::path(path).parent_path().string();
    std::error_code ec;
    const bool archive = access(folder.empty() ? "." : folder.c_str(), W_OK) != 0 &&
                         !std::filesystem::exists(path + "-wal", ec);
    if (e.kind() != StoreErrorKind::read_only || !archive) throw;
  }
  c = std::make_unique<Connection>(path, Connection::Mode::immutable);
  *version = internal::check_schema(*c, internal::migrations());
  return c;
}

}  // namespace

Store::Store(std::unique_ptr<Connection> connection, const StoreOptions& options, bool read_only)
    : connection_(std::move(connection)), options_(options), read_only_(read_only) {}

Store::~Store() = default;

std::unique_ptr<Store> Store::open(const std::string& path, const StoreOptions& options) {
  options.validate();
  auto c = std::make_unique<Connection>(path, Connection::Mode::read_write_create);
  c->set_busy_timeout(options.busy_timeout_ms);
  // Checked before anything is written: a refused file stays as it was.
  internal::check_schema(*c, internal::migrations());
  configure(*c, options, false);
  internal::migrate(*c, internal::migrations());
  std::unique_ptr<Store> store(new Store(std::move(c), options, false));
  if (options.mark_interrupted) store->mark_interrupted();
  return store;
}


std::unique_ptr<Store> Store::open_reader(const std::string& path, const StoreOptions& options) {
  options.validate();
  // Reading never creates: say plainly that nothing is there (SQLite's own
  // "unable to open database file" sends people looking at permissions).
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    const std::string folder = std::filesystem::path(path).parent_path().string();
    if (!folder.empty() && !std::filesystem::is_directory(folder, ec)) {
      throw StoreError(StoreErrorKind::cannot_open,
                       path + ": no store there: the folder " + folder + " does not exist");
    }
    throw StoreError(StoreErrorKind::cannot_open,
                     path + ": no store there (no such file; a run with --db FILE, or affmap serve "
                            "--db FILE, creates one)");
  }
  int version = 0;
  auto c = open_checked_reader(path, options, &version);
  const int latest = internal::migrations().back().version;
  if (version == 0) {
    throw StoreError(StoreErrorKind::not_a_database,
                     path + ": an empty file, not an affmap store (nothing to read)");
  }
  if (version < latest) {
    throw StoreError(StoreErrorKind::invalid,
                     path + ": store schema version " + std::to_string(version) +
                         " must be upgraded to " + std::to_string(latest) +
                         " by opening it once for writing with this affmap (a run with --db FILE)");
  }
  configure(*c, options, true);
  return std::unique_ptr<Store>(new Store(std::move(c), options, true));
}

std::vector<RunId> Store::sweep_interrupted() {
  require_writer("mark interrupted runs");
  const std::size_t before = interrupted_.size();
  mark_interrupted();
  return std::vector<RunId>(interrupted_.begin() + static_cast<std::ptrdiff_t>(before), interrupted_.end());
}

void Store::mark_interrupted() {
  std::vector<std::pair<RunId, std::string>> live;
  {
    internal::Query q(*connection_, kLiveRuns, "looking for interrupted runs");
    while (q.step()) live.emplace_back(q.integer(0), q.is_null(1) ? "" : q.text(1));
  }
  for (const auto& [id, owner] : live) {
    if (!owner.empty() && internal::process_alive(owner)) continue;
    internal::Transaction tx(*connection_, "marking run " + std::to_string(id) + " interrupted");
    const std::string now = internal::utc_now();
    const std::string reason = "its process (" + (owner.empty() ? "unknown" : owner) +
                               ") stopped without closing it";
    internal::Query q(*connection_, kInterrupt, "marking run " + std::to_string(id) + " interrupted");
    q.bind(1, id).bind(2, reason).bind(3, now);
    q.run();
    internal::insert_event(*connection_, id,
                           {"store", "status", {{"from", "running"}, {"to", "interrupted"},
                                                {"reason", reason}}, std::nullopt},
                           now);
    tx.commit();
    interrupted_.push_back(id);
  }
}

void Store::require_writer(const char* what) const {
  if (read_only_) {
    internal::throw_invalid(connection_->path() + ": cannot " + what +
                            ": the store was opened read-only");
  }
}

void Store::require_owner(const RunInfo& run, const char* what) const {
  if (run.owner != internal::this_process_token()) {
    internal::throw_invalid("cannot " + std::string(what) + " run " + std::to_string(run.id) +
                            ": this process does not own it (status " +
                            std::string(to_string(run.status)) + ", owner " +
                            run.owner.value_or("none") + "); call begin_run first");
  }
}

const std::string& Store::path() const { return connection_->path(); }

std::string Store::integrity_check() {
  std::string problems;
  {
    internal::Query q(*connection_, "PRAGMA integrity_check", "checking integrity");
    while (q.step()) {
      if (q.text(0) != "ok") problems += q.text(0) + "\n";
    }
  }
  {
    internal::Query q(*connection_, "PRAGMA foreign_key_check", "checking foreign keys");
    while (q.step()) {
      problems += "foreign key violation in " + q.text(0) + " row " + std::to_string(q.integer(1)) +
                  " (to " + q.text(2) + ")\n";
    }
  }
  return problems.empty() ? "ok" : problems;
}

}  // namespace affmap::db
