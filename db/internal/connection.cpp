#include "db/internal/connection.h"

#include <cstdio>
#include <utility>

#include <sqlite3.h>

#include "db/store_error.h"

namespace affmap::db::internal {
namespace {

StoreErrorKind kind_of(int rc) {
  switch (rc & 0xff) {
    case SQLITE_FULL: return StoreErrorKind::full;
    case SQLITE_READONLY: return StoreErrorKind::read_only;
    case SQLITE_BUSY:
    case SQLITE_LOCKED: return StoreErrorKind::locked;
    case SQLITE_NOTADB: return StoreErrorKind::not_a_database;
    case SQLITE_CORRUPT: return StoreErrorKind::corrupt;
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
    case SQLITE_AUTH: return StoreErrorKind::cannot_open;
    case SQLITE_IOERR: return StoreErrorKind::io;
    case SQLITE_CONSTRAINT:
    case SQLITE_MISMATCH:
    case SQLITE_TOOBIG:
    case SQLITE_RANGE: return StoreErrorKind::invalid;
    default: return StoreErrorKind::other;
  }
}

std::string advice(StoreErrorKind kind, const Connection& c) {
  switch (kind) {
    case StoreErrorKind::full:
      return "the disk (or the store's size cap, max_page_count) is full: free space and retry";
    case StoreErrorKind::read_only:
      return "the file or its folder is read-only: check permissions (SQLite also writes " +
             c.path() + "-wal and " + c.path() + "-shm next to it)";
    case StoreErrorKind::locked:
      return "another connection held the database lock for more than " +
             std::to_string(c.busy_timeout()) +
             " ms: is another affmap (or a sqlite3 shell with an open transaction) writing it?";
    case StoreErrorKind::not_a_database:
      return "the file is not an SQLite database: give the path of an affmap store or of a new file";
    case StoreErrorKind::corrupt:
      return "the file is damaged: keep a copy and try `sqlite3 FILE .recover`";
    case StoreErrorKind::cannot_open:
      return "check that the folder exists and that this user may read and write it";
    case StoreErrorKind::io:
      return "the operating system reported an input/output error: check the disk";
    default:
      return "";
  }
}

std::string uri_escape(const std::string& path) {
  std::string out;
  for (unsigned char c : path) {
    if (c == '%' || c == '?' || c == '#' || c < 0x20) {
      char hex[4];
      std::snprintf(hex, sizeof(hex), "%%%02X", c);
      out += hex;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace

Connection::Connection(const std::string& path, Mode mode) : path_(path), mode_(mode) {
  int flags = (mode == Mode::read_write_create ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE
                                               : SQLITE_OPEN_READONLY) |
              SQLITE_OPEN_NOMUTEX;
  std::string name = path;
  if (mode == Mode::immutable) {
    flags |= SQLITE_OPEN_URI;
    name = "file:" + uri_escape(path) + "?immutable=1";
  }
  const int rc = sqlite3_open_v2(name.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    // The handle carries the message; fail() reads it before we close it.
    try {
      fail(rc, "opening");
    } catch (...) {
      sqlite3_close_v2(db_);
      db_ = nullptr;
      throw;
    }
  }
  sqlite3_extended_result_codes(db_, 1);
  if (mode == Mode::read_write_create && sqlite3_db_readonly(db_, "main") == 1) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw StoreError(StoreErrorKind::read_only,
                     path + ": the file is read-only for this user: check its permissions, or "
                            "open it for reading only");
  }
}

Connection::~Connection() {
  statements_.clear();  // every statement is finalised before the close
  rollback_quietly();
  sqlite3_close_v2(db_);
}

void Connection::exec(const std::string& sql, const std::string& doing) {
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) fail(rc, doing);
}

std::int64_t Connection::query_int(const std::string& sql, const std::string& doing) {
  return std::stoll(query_text(sql, doing));
}

std::string Connection::query_text(const std::string& sql, const std::string& doing) {
  sqlite3_stmt* stmt = nullptr;
  int rc = sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr);
  if (rc != SQLITE_OK) fail(rc, doing);
  rc = sqlite3_step(stmt);
  if (rc != SQLITE_ROW) {
    sqlite3_finalize(stmt);
    fail(rc == SQLITE_DONE ? SQLITE_ERROR : rc, doing);
  }
  const auto* text = sqlite3_column_text(stmt, 0);
  std::string value = text ? reinterpret_cast<const char*>(text) : "";
  sqlite3_finalize(stmt);
  return value;
}

Statement& Connection::statement(const char* sql) {
  auto it = statements_.find(sql);
  if (it == statements_.end()) {
    it = statements_.emplace(sql, std::make_unique<Statement>(*this, sql)).first;
  }
  return *it->second;
}

void Connection::fail(int rc, const std::string& doing) const {
  const StoreErrorKind kind = kind_of(rc);
  std::string message = path_ + ": " + doing + " failed";
  const char* sqlite_message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
  message += std::string(" (") + (sqlite_message ? sqlite_message : sqlite3_errstr(rc)) + ")";
  const std::string hint = advice(kind, *this);
  if (!hint.empty()) message += ": " + hint;
  throw StoreError(kind, message);
}

bool Connection::in_transaction() const { return sqlite3_get_autocommit(db_) == 0; }

void Connection::rollback_quietly() noexcept {
  if (db_ && in_transaction()) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

void Connection::set_busy_timeout(int ms) {
  sqlite3_busy_timeout(db_, ms);
  busy_timeout_ms_ = ms;
}

std::int64_t Connection::last_insert_id() const { return sqlite3_last_insert_rowid(db_); }

ReadTransaction::ReadTransaction(Connection& connection, const std::string& doing)
    : connection_(connection), owns_(!connection.in_transaction()) {
  if (owns_) connection_.exec("BEGIN", doing);
}

ReadTransaction::~ReadTransaction() {
  if (owns_) connection_.rollback_quietly();  // nothing was written: ends the read
}

Transaction::Transaction(Connection& connection, std::string doing)
    : connection_(connection), doing_(std::move(doing)) {
  connection_.exec("BEGIN IMMEDIATE", doing_);
}

Transaction::~Transaction() {
  if (!done_) connection_.rollback_quietly();
}

void Transaction::commit() {
  const int rc = sqlite3_exec(connection_.handle(), "COMMIT", nullptr, nullptr, nullptr);
  done_ = true;
  if (rc != SQLITE_OK) {
    const auto saved = rc;
    try {
      connection_.fail(saved, doing_ + " (commit)");
    } catch (...) {
      connection_.rollback_quietly();
      throw;
    }
  }
}

}  // namespace affmap::db::internal
