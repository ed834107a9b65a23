#pragma once
/// @file
/// The store's failures: an affmap::Error with a kind, so that callers (the
/// run, the API) can react to a full disk differently from a locked file.

#include <string>
#include <string_view>

#include "engine/core/error.h"

namespace affmap::db {

enum class StoreErrorKind {
  full,            ///< disk full or the store's size cap (max_page_count) reached
  read_only,       ///< the file or its folder cannot be written
  locked,          ///< another connection held the lock longer than the busy timeout
  not_a_database,  ///< the file is not SQLite, or not an affmap store
  future_schema,   ///< written by a newer affmap
  corrupt,         ///< SQLite found the file malformed
  cannot_open,     ///< missing folder, permissions
  io,              ///< an input/output error of the operating system
  not_found,       ///< no such run, sample, iteration
  invalid,         ///< a request the store refuses (wrong status, wrong iteration, bad value)
  other,           ///< anything else SQLite reported
};

std::string_view to_string(StoreErrorKind kind);

/// Every failure of the store. The message names the file, what was being
/// done and what to do about it; when it was thrown by a write, nothing of
/// that write is in the file.
class StoreError : public Error {
 public:
  StoreError(StoreErrorKind kind, const std::string& message) : Error(message), kind_(kind) {}
  StoreErrorKind kind() const { return kind_; }

 private:
  StoreErrorKind kind_;
};

}  // namespace affmap::db
