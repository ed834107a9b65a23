#pragma once
/// @file
/// One SQLite connection (RAII), its prepared-statement cache and the
/// translation of SQLite result codes into StoreError messages.

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>

#include "db/internal/statement.h"

struct sqlite3;

namespace affmap::db::internal {

class Connection {
 public:
  /// immutable: read-only for a file no one can write (a read-only folder
  /// without a -wal file): no lock and no -shm are needed.
  enum class Mode { read_write_create, read_only, immutable };

  /// Opens the file (no pragma set, nothing read yet).
  /// @throw StoreError (cannot_open, read_only, ...) naming the path
  Connection(const std::string& path, Mode mode);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// Runs SQL without parameters (pragmas, schema scripts).
  /// @param doing what it is for, for the error message ("creating the schema")
  /// @throw StoreError
  void exec(const std::string& sql, const std::string& doing);

  /// A single integer from a pragma or a query without parameters.
  std::int64_t query_int(const std::string& sql, const std::string& doing);
  /// A single text value, likewise.
  std::string query_text(const std::string& sql, const std::string& doing);

  /// The cached prepared statement for this SQL text (prepared on first
  /// use). Use it through a Query, which resets it.
  Statement& statement(const char* sql);

  /// Throws the StoreError for SQLite result code rc.
  [[noreturn]] void fail(int rc, const std::string& doing) const;

  /// True while a transaction is open.
  bool in_transaction() const;
  /// ROLLBACK if a transaction is open (never throws).
  void rollback_quietly() noexcept;

  /// Rowid of the last INSERT on this connection.
  std::int64_t last_insert_id() const;

  sqlite3* handle() const { return db_; }
  const std::string& path() const { return path_; }
  Mode mode() const { return mode_; }
  /// Busy timeout in milliseconds (for messages).
  void set_busy_timeout(int ms);
  int busy_timeout() const { return busy_timeout_ms_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  Mode mode_;
  int busy_timeout_ms_ = 0;
  std::unordered_map<const char*, std::unique_ptr<Statement>> statements_;
};

/// BEGIN IMMEDIATE (the write lock is taken at once, so a transaction never
/// fails half-way for a lock); rolled back on destruction unless committed.
class Transaction {
 public:
  /// @param doing for error messages
  Transaction(Connection& connection, std::string doing);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  /// COMMIT; durable on return (synchronous = FULL).
  /// @throw StoreError; the transaction is then rolled back
  void commit();

 private:
  Connection& connection_;
  std::string doing_;
  bool done_ = false;
};

/// A read transaction: everything read while it lives comes from one
/// consistent state of the file, whatever writers commit meanwhile. A no-op
/// inside a (write) transaction.
class ReadTransaction {
 public:
  ReadTransaction(Connection& connection, const std::string& doing);
  ~ReadTransaction();
  ReadTransaction(const ReadTransaction&) = delete;
  ReadTransaction& operator=(const ReadTransaction&) = delete;

 private:
  Connection& connection_;
  bool owns_;
};

}  // namespace affmap::db::internal
