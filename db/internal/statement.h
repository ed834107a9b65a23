#pragma once
/// @file
/// A prepared statement and the RAII Query that binds, steps and resets it.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3_stmt;

namespace affmap::db::internal {

class Connection;

/// Owned by the Connection's cache; never used directly.
class Statement {
 public:
  Statement(Connection& connection, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  sqlite3_stmt* handle() const { return stmt_; }
  Connection& connection() const { return connection_; }
  const char* sql() const { return sql_; }

 private:
  Connection& connection_;
  const char* sql_;
  sqlite3_stmt* stmt_ = nullptr;
};

/// One use of a cached statement: bind parameters (1-based), step through
/// rows, read columns (0-based). The statement is reset and its bindings
/// cleared on destruction, so no read transaction stays open by accident.
class Query {
 public:
  /// @param doing for error messages ("appending iteration 12 of run 3")
  Query(Connection& connection, const char* sql, std::string doing);
  ~Query();
  Query(const Query&) = delete;
  Query& operator=(const Query&) = delete;

  Query& bind(int index, std::int64_t value);
  Query& bind(int index, double value);
  Query& bind(int index, std::optional<double> value);
  Query& bind(int index, std::string_view text);
  Query& bind(int index, const char* text) { return bind(index, std::string_view(text)); }
  Query& bind_blob(int index, const std::vector<std::uint8_t>& bytes);
  Query& bind_null(int index);

  /// Advances: true when a row is available.
  /// @throw StoreError
  bool step();
  /// Steps a statement that returns no row.
  void run();

  bool is_null(int column) const;
  std::int64_t integer(int column) const;
  double real(int column) const;
  std::optional<double> optional_real(int column) const;
  std::string text(int column) const;
  std::vector<std::uint8_t> blob(int column) const;

 private:
  void check_bind(int rc);

  Statement& statement_;
  std::string doing_;
};

}  // namespace affmap::db::internal
