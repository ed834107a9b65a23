#pragma once
// Shared helpers of the store's tests: a temp folder, raw SQL on the file
// through a separate connection, and a run begun in this process.

#include <sqlite3.h>

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "db/store.h"
#include "tests/support/temp_dir.h"

namespace affmap::db::testing {

using affmap::testing::TempDir;

/// A plain sqlite3 connection to the same file (what a researcher's shell,
/// or another process, would use).
class RawDb {
 public:
  explicit RawDb(const std::string& path, int flags = SQLITE_OPEN_READWRITE) {
    if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      throw std::runtime_error("raw open failed: " + std::string(sqlite3_errmsg(db_)));
    }
  }
  ~RawDb() { sqlite3_close_v2(db_); }
  RawDb(const RawDb&) = delete;
  RawDb& operator=(const RawDb&) = delete;

  /// Runs SQL; returns the error message, "" when it succeeded.
  std::string exec(const std::string& sql) {
    char* message = nullptr;
    const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
    std::string out = rc == SQLITE_OK ? "" : (message ? message : "error");
    sqlite3_free(message);
    return out;
  }
  /// The first column of the first row as text ("" when no row).
  std::string text(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
      throw std::runtime_error("raw prepare failed: " + std::string(sqlite3_errmsg(db_)));
    }
    std::string out;
    if (sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0)) {
      out = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
    return out;
  }
  long long integer(const std::string& sql) { return std::stoll(text(sql)); }

 private:
  sqlite3* db_ = nullptr;
};

inline NewRun new_run(const std::string& name = "push-boxes") {
  NewRun r;
  r.name = name;
  r.config = {{"affordance", "pushable"}, {"primitive", "push"}, {"seed", 7}};
  r.tags = {"sim", "baseline"};
  r.notes = "first try";
  r.code_version = "0.1.0 (test)";
  return r;
}

/// Options for tests: no scenes unless asked, snapshot every 4.
inline StoreOptions test_options() {
  StoreOptions o;
  o.snapshot_every = 4;
  o.busy_timeout_ms = 2000;
  return o;
}

}  // namespace affmap::db::testing
