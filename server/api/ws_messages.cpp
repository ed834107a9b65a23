#include "server/api/ws_messages.h"

#include "server/api/api_error.h"
#include "server/api/json_input.h"

namespace affmap::server::api {
namespace {

std::set<std::string> stream_set(const std::vector<std::string>& names, const std::string& field) {
  std::set<std::string> out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!kStreams.count(names[i])) {
      std::string list;
      for (const auto& s : kStreams) list += (list.empty() ? "" : ", ") + s;
      throw invalid_field(field + "[" + std::to_string(i) + "]",
                          "no stream \"" + names[i] + "\" (streams: " + list + ")");
    }
    out.insert(names[i]);
  }
  return out;
}

}  // namespace

ClientMessage parse_client_message(std::string_view text) {
  const nlohmann::json message = parse_json(text);
  Fields f(message);
  const std::optional<std::string> op = f.choice("op", {"subscribe", "unsubscribe", "ping", "ack"});
  if (!op) throw invalid_field("op", "required: subscribe, unsubscribe, ping or ack");
  if (*op == "ack") {
    Ack ack;
    ack.maps = f.integer("maps", 1, 1 << 20).value_or(1);
    f.finish();
    return ack;
  }
  if (*op == "ping") {
    Ping ping;
    if (const nlohmann::json* id = f.any("id")) ping.id = *id;
    f.finish();
    return ping;
  }
  const std::optional<std::int64_t> run = f.integer("run", 1, INT64_MAX);
  if (!run) throw invalid_field("run", "required: a run id");
  if (*op == "unsubscribe") {
    Unsubscribe u;
    u.run = *run;
    if (auto streams = f.strings("streams", kStreams.size() * 2, 1, 32)) u.streams = stream_set(*streams, "streams");
    f.finish();
    return u;
  }
  Subscribe s;
  s.run = *run;
  const auto streams = f.strings("streams", kStreams.size() * 2, 1, 32);
  if (!streams || streams->empty()) throw invalid_field("streams", "required: at least one stream");
  s.streams = stream_set(*streams, "streams");
  s.max_points = f.integer("max_points", 1, kMaxPoints).value_or(kDefaultMaxPoints);
  s.metrics_from = f.integer("metrics_from", 0, INT64_MAX).value_or(1);
  s.events_after = f.integer("events_after", 0, INT64_MAX).value_or(0);
  s.map_window = f.integer("map_window", 1, 64);
  f.finish();
  return s;
}

}  // namespace affmap::server::api
