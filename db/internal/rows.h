#pragma once
/// @file
/// Reading and writing rows shared by the Store's files.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "db/records.h"

namespace affmap::db::internal {

class Connection;

/// The run row with its counts; nullopt when there is none.
std::optional<RunInfo> read_run(Connection& c, RunId id);
/// @throw StoreError not_found naming the id
RunInfo require_run(Connection& c, RunId id);

/// Inserts an event at `at`.
/// @throw StoreError invalid on an empty origin or kind, a detail that is
///        not an object
void insert_event(Connection& c, RunId id, const Event& event, const std::string& at);

/// Parses JSON the store wrote.
/// @throw StoreError corrupt naming `what`
nlohmann::json parse_stored_json(const std::string& text, const std::string& what);

/// JSON as text.
/// @throw StoreError invalid naming `what` when a string is not UTF-8
std::string dump_json(const nlohmann::json& json, const std::string& what);

[[noreturn]] void throw_not_found(const std::string& what);
[[noreturn]] void throw_invalid(const std::string& what);

}  // namespace affmap::db::internal
