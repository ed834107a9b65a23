#include "db/internal/process.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

namespace affmap::db::internal {
namespace {

std::string host_name() {
  char name[256] = {0};
  if (gethostname(name, sizeof(name) - 1) != 0) return "unknown-host";
  return name;
}

/// Field 22 of /proc/PID/stat (start time in clock ticks since boot), or ""
/// when there is no such process.
std::string start_ticks(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat;
  if (!in || !std::getline(in, stat)) return "";
  // The command name (field 2) may hold spaces: fields restart after ')'.
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return "";
  std::istringstream fields(stat.substr(close + 2));
  std::string field;
  for (int i = 3; i <= 22 && fields >> field; ++i) {
    if (i == 22) return field;
  }
  return "";
}

}  // namespace

const std::string& this_process_token() {
  static const std::string token = host_name() + ":" + std::to_string(getpid()) + ":" +
                                   start_ticks(static_cast<long>(getpid()));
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
  const std::string ticks = start_ticks(pid);
  return !ticks.empty() && ticks == token.substr(last + 1);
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
