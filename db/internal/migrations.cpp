#include "db/internal/migrations.h"

#include <string>

#include "db/internal/connection.h"
#include "db/store_error.h"

namespace affmap::db::internal {
namespace {

/// The application id and version as read from the header, before any write.
struct Header {
  std::int64_t application_id = 0;
  std::int64_t version = 0;
  std::int64_t objects = 0;
};

Header read_header(Connection& c) {
  Header h;
  h.application_id = c.query_int("PRAGMA application_id", "reading the file header");
  h.version = c.query_int("PRAGMA user_version", "reading the file header");
  h.objects = c.query_int("SELECT count(*) FROM sqlite_master", "reading the file header");
  return h;
}

void check_header(const Connection& c, const Header& h, int latest) {
  if (h.application_id != 0 && h.application_id != kApplicationId) {
    throw StoreError(StoreErrorKind::not_a_database,
                     c.path() + ": an SQLite database of another program (application_id " +
                         std::to_string(h.application_id) +
                         "), not an affmap store: give the path of an affmap store or of a new file");
  }
  if (h.application_id == 0 && (h.version != 0 || h.objects != 0)) {
    throw StoreError(StoreErrorKind::not_a_database,
                     c.path() + ": an SQLite database that is not an affmap store (" +
                         std::to_string(h.objects) +
                         " schema objects, no affmap stamp): give the path of an affmap store "
                         "or of a new file");
  }
  if (h.version > latest) {
    throw StoreError(StoreErrorKind::future_schema,
                     c.path() + ": store schema version " + std::to_string(h.version) +
                         " is newer than this affmap supports (" + std::to_string(latest) +
                         "): upgrade affmap; the file was not modified");
  }
}

int latest_version(const std::vector<Migration>& steps) {
  return steps.empty() ? 0 : steps.back().version;
}

}  // namespace

const std::vector<Migration>& migrations() {
  static const std::vector<Migration> steps = {
      {1, "initial schema", schema_sql()},
  };
  return steps;
}

int check_schema(Connection& connection, const std::vector<Migration>& steps) {
  const Header header = read_header(connection);
  check_header(connection, header, latest_version(steps));
  return static_cast<int>(header.version);
}

void migrate(Connection& connection, const std::vector<Migration>& steps) {
  const int latest = latest_version(steps);
  Transaction tx(connection, "upgrading the store schema");
  // Another process may have upgraded it between the check and the lock.
  const Header locked = read_header(connection);
  check_header(connection, locked, latest);
  if (locked.version == latest) return;
  for (const Migration& step : steps) {
    if (step.version <= locked.version) continue;
    connection.exec(step.sql, "upgrading the store schema to version " +
                                  std::to_string(step.version) + " (" + step.name + ")");
  }
  connection.exec("PRAGMA application_id = " + std::to_string(kApplicationId),
                  "stamping the store");
  connection.exec("PRAGMA user_version = " + std::to_string(latest), "stamping the store");
  tx.commit();
}

}  // namespace affmap::db::internal
