#pragma once
/// @file
/// The run manager's own parts, shared by its files (run_manager.cpp: the
/// commands; run_registry.cpp: the runs the server knows; presets.cpp: the
/// presets it offers; run_publisher.h: what a live run shows;
/// run_worker.cpp: the worker's loop; run_entry.h: a run's entry in the
/// registry and its summary; stored_maps.cpp: the maps of a stored run;
/// requirements.cpp: the models a new run requires).
/// Not for use outside server/live.

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/explore/experiment_config.h"
#include "engine/perception/affordances_map.h"
#include "server/live/run_entry.h"
#include "server/live/run_registry.h"
#include "server/live/run_manager.h"

namespace affmap::server::live {

using db::RunStatus;
using Clock = std::chrono::steady_clock;

/// Nice value of run workers (I/O threads stay at the process's).
constexpr int kWorkerNice = 5;

/// How long a relabel waits for a run's worker to wind down once the run ended.
constexpr std::chrono::seconds kEndingWait{10};

struct RunManager::Live {
  enum class State { starting, running, paused, ending, done };
  std::int64_t id = 0;
  std::thread thread;
  /// Guards everything below except `thread` and `id` (set before the
  /// worker starts): the worker and the API threads that queue commands,
  /// pause or stop it. Taken after RunManager::mutex_, never before.
  std::mutex m;
  std::condition_variable cv;  // with m: a command, a state change, shutdown
  State state = State::starting;
  bool pause_requested = false, stop_requested = false, shutdown = false, awaiting = false;
  std::string pause_origin, pause_reason, stop_origin, stop_reason;
  Clock::time_point awaiting_since;
  /// The run's robot while the worker holds it (stop cancels its action).
  robot::Robot* robot = nullptr;
  /// Commands run by the worker between iterations, with its store and
  /// run; the reply gets what the command returns (null: the run's summary).
  struct Command {
    std::function<nlohmann::json(db::Store&, Run&)> apply;
    Reply reply;
  };
  std::deque<Command> commands;
};

inline std::string command_origin(const std::string& origin) { return origin.empty() ? "operator" : origin; }

inline core::Rgb colour_or(const std::string& text, core::Rgb fallback) {
  try {
    return engine::perception::parse_colour(text);
  } catch (const Error&) {
    return fallback;
  }
}

/// The colours the run's record gives its requirements' layers
/// ("required_colours"), in the requirements' order (orange for those
/// without one).
inline std::vector<core::Rgb> required_colours(const nlohmann::json& stored,
                                        const std::vector<engine::explore::Requirement>& requirements) {
  const nlohmann::json colours = stored.is_object() ? stored.value("required_colours", nlohmann::json::object())
                                                    : nlohmann::json::object();
  std::vector<core::Rgb> out;
  for (const auto& r : requirements) {
    const nlohmann::json c = colours.is_object() ? colours.value(r.name, nlohmann::json("")) : nlohmann::json("");
    out.push_back(colour_or(c.is_string() ? c.get<std::string>() : "", {245, 130, 48}));
  }
  return out;
}

}  // namespace affmap::server::live
