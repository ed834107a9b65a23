#include "db/run_status.h"

#include <string>

#include "engine/core/error.h"

namespace affmap::db {
namespace {

constexpr RunStatus kAll[] = {RunStatus::created,  RunStatus::running, RunStatus::paused,
                              RunStatus::finished, RunStatus::stopped, RunStatus::failed,
                              RunStatus::interrupted};

}  // namespace

std::string_view to_string(RunStatus status) {
  switch (status) {
    case RunStatus::created: return "created";
    case RunStatus::running: return "running";
    case RunStatus::paused: return "paused";
    case RunStatus::finished: return "finished";
    case RunStatus::stopped: return "stopped";
    case RunStatus::failed: return "failed";
    case RunStatus::interrupted: return "interrupted";
  }
  return "?";
}

RunStatus parse_run_status(std::string_view text) {
  for (RunStatus s : kAll) {
    if (to_string(s) == text) return s;
  }
  throw Error("unknown run status \"" + std::string(text) +
              "\" (expected created, running, paused, finished, stopped, failed or interrupted)");
}

bool can_begin(RunStatus status) {
  return status == RunStatus::created || status == RunStatus::interrupted ||
         status == RunStatus::stopped || status == RunStatus::failed;
}

bool can_set(RunStatus from, RunStatus to) {
  const bool live = from == RunStatus::running || from == RunStatus::paused;
  switch (to) {
    case RunStatus::running: return from == RunStatus::paused;
    case RunStatus::paused: return from == RunStatus::running;
    case RunStatus::finished:
    case RunStatus::stopped:
    case RunStatus::failed: return live;
    case RunStatus::created:
    case RunStatus::interrupted: return false;
  }
  return false;
}

}  // namespace affmap::db
