#pragma once
/// @file
/// Where the run manager sends what subscribers see (docs/api.md,
/// "WebSocket"). The network layer implements it; the manager calls it from
/// run workers and API threads, never holding its own locks.

#include <cstdint>
#include <memory>

#include <nlohmann/json_fwd.hpp>

#include "server/live/map_frame.h"

namespace affmap::server::live {

class Hub {
 public:
  virtual ~Hub() = default;
  /// A run's summary: after an iteration (to_everyone false: subscribers of
  /// its "state" stream) or on a status change or creation (every session).
  virtual void state(std::int64_t run, const nlohmann::json& summary, bool to_everyone) = 0;
  /// Metric rows of new iterations (subscribers of "metrics").
  virtual void metrics(std::int64_t run, const nlohmann::json& rows) = 0;
  /// New events, oldest first (subscribers of "events").
  virtual void events(std::int64_t run, const nlohmann::json& events) = 0;
  /// The run's newest scene and maps (subscribers of each map stream).
  virtual void maps(std::int64_t run, const std::shared_ptr<const MapSource>& maps) = 0;
  /// A message for every session ({"op": "awaiting_label", ...}, {"op": "deleted", ...}).
  virtual void broadcast(const nlohmann::json& message) = 0;
};

}  // namespace affmap::server::live
