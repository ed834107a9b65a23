#pragma once
/// @file
/// The life of a run, as stored in runs.status.

#include <string_view>

namespace affmap::db {

/// created → running ⇄ paused → finished | stopped | failed. A run that was
/// running (or paused) when its process died is found `interrupted` at the
/// next open. interrupted, stopped and failed runs can be resumed
/// (Store::begin_run), finished ones cannot.
enum class RunStatus { created, running, paused, finished, stopped, failed, interrupted };

std::string_view to_string(RunStatus status);
/// @throw affmap::Error naming the text when it is not a status
RunStatus parse_run_status(std::string_view text);

/// Whether Store::begin_run may (re)start a run in this status.
bool can_begin(RunStatus status);
/// Whether Store::set_status may move a run from `from` to `to` (running is
/// reached by begin_run, or from paused).
bool can_set(RunStatus from, RunStatus to);

}  // namespace affmap::db
