#pragma once
/// @file
/// Who writes a run: a token naming this process, and whether the process a
/// token names is still alive (so that a run left `running` by a dead
/// process is told from one being written right now).

#include <string>

namespace affmap::db::internal {

/// "host:pid:start-ticks" of this process (start time from /proc, so that a
/// recycled pid is not mistaken for the writer); a forked child has its own.
const std::string& this_process_token();

/// False when the token names a process of this host that no longer runs
/// (a zombie, killed and not yet reaped, counts as gone), or any process of
/// another host (a store is never shared over a network:
/// a file brought from another machine has no live writer here).
bool process_alive(const std::string& token);

/// Now, UTC, "YYYY-MM-DDTHH:MM:SS.mmmZ".
std::string utc_now();

}  // namespace affmap::db::internal
