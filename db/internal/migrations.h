#pragma once
/// @file
/// The schema's versions and the forward migrations run at open.

#include <cstdint>
#include <string>
#include <vector>

namespace affmap::db::internal {

class Connection;

/// PRAGMA application_id of an affmap store: "AFMP".
constexpr std::int64_t kApplicationId = 0x41464D50;

/// The text of db/schema.sql, compiled in.
const char* schema_sql();

/// One step: SQL that takes a store from version − 1 to version.
struct Migration {
  int version = 0;
  std::string name;
  std::string sql;
};

/// This program's steps, version 1 first; the last one's version is the
/// schema version it writes.
const std::vector<Migration>& migrations();

/// Checks the file without writing anything: an empty file, or an affmap
/// store not newer than the last of `steps`.
/// @return the file's schema version (0 for an empty file)
/// @throw StoreError not_a_database (another program's SQLite file, or not
///        SQLite), future_schema (newer than the last step), or what SQLite
///        reported
int check_schema(Connection& connection, const std::vector<Migration>& steps);

/// Brings a checked file to the last version of `steps` in one transaction
/// (all steps or none: the file is unchanged when one fails). An empty file
/// becomes a store.
/// @throw StoreError as check_schema(), or the failing step's error
void migrate(Connection& connection, const std::vector<Migration>& steps);

}  // namespace affmap::db::internal
