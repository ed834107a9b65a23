#pragma once
/// @file
/// The client's WebSocket messages (docs/api.md, "Client messages"),
/// checked field by field.

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

namespace affmap::server::api {

/// Every stream a client may subscribe to.
inline const std::set<std::string> kStreams{"state",  "metrics",   "events",     "scene",
                                            "relevance", "choice", "affordances"};
inline constexpr std::int64_t kDefaultMaxPoints = 50000;
/// The largest point budget of a scene frame: every point of any depth camera.
inline constexpr std::int64_t kMaxPoints = 1000000;

struct Subscribe {
  std::int64_t run = 0;
  std::set<std::string> streams;
  std::int64_t max_points = kDefaultMaxPoints;
  std::int64_t metrics_from = 1;
  std::int64_t events_after = 0;
  /// Maps this session may have sent and not yet acknowledged ({"op":
  /// "ack"}), across its subscriptions; nullopt: no acknowledgements, as
  /// fast as the socket takes them. Range [1, 64].
  std::optional<std::int64_t> map_window;
};

struct Unsubscribe {
  std::int64_t run = 0;
  /// nullopt: every stream of that run.
  std::optional<std::set<std::string>> streams;
};

/// The client has received `maps` map frames (flow control, see
/// Subscribe::map_window).
struct Ack {
  std::int64_t maps = 1;
};

struct Ping {
  nlohmann::json id;  ///< echoed back (any JSON value, null when absent)
};

using ClientMessage = std::variant<Subscribe, Unsubscribe, Ping, Ack>;

/// @throw ApiError 400 ("malformed JSON", or naming the field: "op",
///        "streams[1]", "max_points"...)
ClientMessage parse_client_message(std::string_view text);

}  // namespace affmap::server::api
