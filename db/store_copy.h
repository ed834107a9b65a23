#pragma once
/// @file
/// A whole store copied while its writer goes on: how a task of a sweep
/// keeps its SQLite file on the node's local disk and still leaves a copy
/// in the sweep's shared folder (a network file system, where SQLite
/// itself must never write).

#include <string>

namespace affmap::db {

/// Writes a consistent copy of the store at `from` to `to`: every iteration
/// committed when the copy starts, none half. SQLite writes the copy on the
/// local disk beside `from` (VACUUM INTO); it is then copied to
/// `to`'s folder under a temporary name and renamed over `to`, so a reader
/// of `to` sees the old copy or the new one, never a part. `to`'s folder
/// may be on a network file system: nothing there is opened by SQLite.
/// @throw StoreError cannot_open when `from` is not there; affmap::Error
///        naming the path when the copy cannot be written
void copy_store(const std::string& from, const std::string& to);

}  // namespace affmap::db
