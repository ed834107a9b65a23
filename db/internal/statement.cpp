#include "db/internal/statement.h"

#include <utility>

#include <sqlite3.h>

#include "db/internal/connection.h"

namespace affmap::db::internal {

Statement::Statement(Connection& connection, const char* sql)
    : connection_(connection), sql_(sql) {
  const int rc = sqlite3_prepare_v3(connection.handle(), sql, -1, SQLITE_PREPARE_PERSISTENT,
                                    &stmt_, nullptr);
  if (rc != SQLITE_OK) connection.fail(rc, std::string("preparing \"") + sql + "\"");
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Query::Query(Connection& connection, const char* sql, std::string doing)
    : statement_(connection.statement(sql)), doing_(std::move(doing)) {}

Query::~Query() {
  sqlite3_reset(statement_.handle());
  sqlite3_clear_bindings(statement_.handle());
}

void Query::check_bind(int rc) {
  if (rc != SQLITE_OK) statement_.connection().fail(rc, doing_ + " (binding)");
}

Query& Query::bind(int index, std::int64_t value) {
  check_bind(sqlite3_bind_int64(statement_.handle(), index, value));
  return *this;
}

Query& Query::bind(int index, double value) {
  check_bind(sqlite3_bind_double(statement_.handle(), index, value));
  return *this;
}

Query& Query::bind(int index, std::optional<double> value) {
  return value ? bind(index, *value) : bind_null(index);
}

Query& Query::bind(int index, std::string_view text) {
  check_bind(sqlite3_bind_text64(statement_.handle(), index, text.data(), text.size(),
                                 SQLITE_TRANSIENT, SQLITE_UTF8));
  return *this;
}

Query& Query::bind_blob(int index, const std::vector<std::uint8_t>& bytes) {
  // A zero-length blob must still be a blob, not NULL: give a valid pointer.
  static const std::uint8_t empty = 0;
  check_bind(sqlite3_bind_blob64(statement_.handle(), index,
                                 bytes.empty() ? &empty : bytes.data(), bytes.size(),
                                 SQLITE_TRANSIENT));
  return *this;
}

Query& Query::bind_null(int index) {
  check_bind(sqlite3_bind_null(statement_.handle(), index));
  return *this;
}

bool Query::step() {
  const int rc = sqlite3_step(statement_.handle());
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  statement_.connection().fail(rc, doing_);
}

void Query::run() {
  while (step()) {
  }
}

bool Query::is_null(int column) const {
  return sqlite3_column_type(statement_.handle(), column) == SQLITE_NULL;
}

std::int64_t Query::integer(int column) const {
  return sqlite3_column_int64(statement_.handle(), column);
}

double Query::real(int column) const { return sqlite3_column_double(statement_.handle(), column); }

std::optional<double> Query::optional_real(int column) const {
  if (is_null(column)) return std::nullopt;
  return real(column);
}

std::string Query::text(int column) const {
  const auto* p = sqlite3_column_text(statement_.handle(), column);
  const int n = sqlite3_column_bytes(statement_.handle(), column);
  return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n))
           : std::string();
}

std::vector<std::uint8_t> Query::blob(int column) const {
  const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(statement_.handle(), column));
  const int n = sqlite3_column_bytes(statement_.handle(), column);
  return p ? std::vector<std::uint8_t>(p, p + n) : std::vector<std::uint8_t>();
}

}  // namespace affmap::db::internal
