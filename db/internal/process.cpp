#include "db/internal/process.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>

namespace affmap::db::internal {
namespace {

std::string host_name() {
  char name[256] = {0};
  if (gethostname(name, sizeof(name) - 1) != 0) return "unknown-host";
  return name;
}

struct ProcessStat {
  char state = '?';         // field 3: R, S, D, Z (zombie), X (dead)...
  std::string start_ticks;  // field 22: start time in clock ticks since boot
};

/// Fields 3 and 22 of /proc/PID/stat, or nullopt when there is no such process.
std::optional<ProcessStat> process_stat(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!in || !std::getline(in, stat)) return std::nullopt;
  // The command name (field 2) may hold spaces: fields restart after ')'.
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream fields(stat.substr(close + 2));
  ProcessStat out;
  std::string field;
  for (int i = 3; i <= 22 && fields >> field; ++i) {
    if (i == 3) out.state = field.empty() ? '?' : field[0];
    if (i == 22) {
      out.start_ticks = field;
      return out;
    }
  }
  return std::nullopt;
}

}  // namespace

const std::string& this_process_token() {
  // Computed again in a forked child, which would otherwise inherit its
  // parent's token and write as if it were the parent.
  static std::mutex mutex;  // guards token and token_pid
  static std::string token;
  static pid_t token_pid = 0;
  std::lock_guard<std::mutex> lock(mutex);
  const pid_t pid = getpid();
  if (pid != token_pid) {
    token = host_name() + ":" + std::to_string(pid) + ":" +
            process_stat(static_cast<long>(pid)).value_or(ProcessStat{}).start_ticks;
    token_pid = pid;
  }
  return token;
}

bool process_alive(const std::string& token) {
  const auto last = token.rfind(':');
  const auto middle = last == std::string::npos ? last : token.rfind(':', last - 1);
  if (middle == std::string::npos) return false;
  if (token.substr(0, middle) != host_name()) return false;
  long pid = 0;
  try {
    pid = std::stol(token.substr(middle + 1, last - middle - 1));
  } catch (...) {
    return false;
  }
  // A killed process stays a zombie until its parent reaps it: it writes
  // nothing any more, so it is as gone as one that was reaped.
  const std::optional<ProcessStat> stat = process_stat(pid);
  return stat && stat->state != 'Z' && stat->state != 'X' && !stat->start_ticks.empty() &&
         stat->start_ticks == token.substr(last + 1);
}

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[64];
  std::snprintf(text, sizeof(text), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(ms % 1000));
  return text;
}

}  // namespace affmap::db::internal
