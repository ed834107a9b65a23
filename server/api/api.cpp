#include "server/api/api.h"

#include <chrono>
#include <set>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "server/api/api_error.h"
#include "server/api/json_input.h"
#include "server/api/run_requests.h"
#include "server/api/ws_messages.h"
#include "server/live/records_json.h"
#include "server/run/run_export.h"

namespace affmap::server::api {
namespace {

using nlohmann::json;
using live::event_json;
using live::sample_json;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 1;
  while (start <= path.size()) {
    std::size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    parts.push_back(path.substr(start, end - start));
    start = end + 1;
  }
  if (!parts.empty() && parts.back().empty()) parts.pop_back();  // a trailing slash
  return parts;
}

std::int64_t parse_id(const std::string& text, const std::string& what) {
  std::int64_t value = 0;
  if (text.empty() || text.size() > 18) throw not_found("no " + what + " \"" + text + "\"");
  for (char c : text) {
    if (c < '0' || c > '9') throw not_found("no " + what + " \"" + text + "\"");
    value = value * 10 + (c - '0');
  }
  return value;
}

ApiError method_not_allowed(const std::string& allow) {
  return ApiError(405, "method not allowed", "this path takes " + allow);
}

core::Label parse_label_field(Fields& f) {
  const std::optional<std::string> label = f.choice("label", {"effect", "no_effect"});
  if (!label) throw invalid_field(f.path_of("label"), "required: effect or no_effect");
  return *label == "effect" ? core::Label::effect : core::Label::no_effect;
}

/// The command body {"who", "reason"}; both optional.
struct Command {
  std::string origin, reason;
};

Command parse_command(const ApiRequest& request) {
  const json body = parse_json(request.body, true);
  Fields f(body);
  const auto who = f.string("who", 1, 64);
  const auto reason = f.string("reason", 0, 1000);
  f.finish();
  return {who ? "operator:" + *who : request.origin, reason.value_or("")};
}

}  // namespace

/// Read-only store connections, one per concurrent reader (the API threads).
class Api::Readers {
 public:
  explicit Readers(std::string path) : path_(std::move(path)) {}

  class Lease {
   public:
    Lease(Readers& pool, std::unique_ptr<db::Store> store) : pool_(pool), store_(std::move(store)) {}
    ~Lease() { pool_.give_back(std::move(store_)); }
    db::Store& operator*() { return *store_; }
    db::Store* operator->() { return store_.get(); }

   private:
    Readers& pool_;
    std::unique_ptr<db::Store> store_;
  };

  Lease take() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!idle_.empty()) {
        auto store = std::move(idle_.back());
        idle_.pop_back();
        return Lease(*this, std::move(store));
      }
    }
    return Lease(*this, db::Store::open_reader(path_));
  }

 private:
  void give_back(std::unique_ptr<db::Store> store) {
    if (!store) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (idle_.size() < 8) idle_.push_back(std::move(store));
  }

  std::string path_;
  std::mutex mutex_;  // guards idle_ (requests borrow and return readers concurrently)
  std::vector<std::unique_ptr<db::Store>> idle_;
};

ApiResponse json_response(int status, const json& body) {
  ApiResponse r;
  r.status = status;
  r.body = body.dump(-1, ' ', false, json::error_handler_t::replace);
  return r;
}

ApiResponse error_response(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const ApiError& e) {
    return json_response(e.status(), e.body());
  } catch (const live::CommandError& e) {
    const ApiError a = api_error(e);
    return json_response(a.status(), a.body());
  } catch (const db::StoreError& e) {
    switch (e.kind()) {
      case db::StoreErrorKind::not_found: return json_response(404, {{"error", "not found"}, {"detail", e.what()}});
      case db::StoreErrorKind::invalid: return json_response(409, {{"error", "conflict"}, {"detail", e.what()}});
      default:
        spdlog::error("store error answering a request: {}", e.what());
        return json_response(500, {{"error", "store error"}, {"detail", e.what()}});
    }
  } catch (const Error& e) {
    return json_response(400, {{"error", "invalid request"}, {"detail", e.what()}});
  } catch (const std::exception& e) {
    spdlog::error("unexpected error answering a request: {}", e.what());
    return json_response(500, {{"error", "internal error"}, {"detail", e.what()}});
  } catch (...) {
    return json_response(500, {{"error", "internal error"}, {"detail", "unknown exception"}});
  }
}

Api::Api(live::RunManager& manager, std::string version, std::string revision)
    : manager_(manager),
      version_(std::move(version)),
      revision_(std::move(revision)),
      readers_(std::make_shared<Readers>(manager.options().db_path)),
      started_(now_s()) {}

void Api::handle(const ApiRequest& request, Respond respond) {
  try {
    route(request, respond);
  } catch (...) {
    if (respond) respond(error_response(std::current_exception()));
  }
}

json Api::metrics_rows(std::int64_t id, std::int64_t from) {
  manager_.summary(id);  // 404 for an unknown run
  auto store = readers_->take();
  json rows = json::array();
  std::int64_t current = -1;
  for (const db::StoredMetric& metric : store->metrics(id, from)) {
    if (metric.iteration != current) {
      rows.push_back({{"iteration", metric.iteration}});
      current = metric.iteration;
    }
    rows.back()[metric.metric.name] = metric.metric.value ? json(*metric.metric.value) : json();
  }
  return rows;
}

json Api::events(std::int64_t id, std::int64_t after) {
  manager_.summary(id);
  auto store = readers_->take();
  json events = json::array();
  for (const db::StoredEvent& e : store->events(id, after)) events.push_back(event_json(e));
  return events;
}

void Api::route(const ApiRequest& request, Respond& respond) {
  const std::vector<std::string> p = split_path(request.path);
  const std::string& m = request.method;
  auto reply = [&](int status, const json& body) {
    Respond r = std::move(respond);
    respond = nullptr;
    r(json_response(status, body));
  };
  if (p.size() < 2 || p[0] != "api") throw not_found("no API path " + request.path);
  const std::string& top = p[1];
  if (top == "health" && p.size() == 2) {
    if (m != "GET") throw method_not_allowed("GET");
    return reply(200, {{"status", "ok"},
                       {"version", version_},
                       {"revision", revision_},
                       {"uptime_s", now_s() - started_},
                       {"robot", to_string(manager_.options().robot)},
                       {"runs", {{"live", manager_.live_count()}, {"total", manager_.run_count()}}}});
  }
  if (top == "presets" && p.size() == 2) {
    if (m != "GET") throw method_not_allowed("GET");
    return reply(200, manager_.presets());
  }
  if (top != "runs") throw not_found("no API path " + request.path);
  if (p.size() == 2) {
    if (m == "GET") {
      ApiResponse r;
      manager_.recheck_owners();
      r.body = *manager_.runs_body();
      Respond done = std::move(respond);
      respond = nullptr;
      return done(std::move(r));
    }
    if (m == "POST") {
      const json summary = manager_.create(parse_create_request(parse_json(request.body)), request.origin);
      Respond done = std::move(respond);
      respond = nullptr;
      ApiResponse r = json_response(201, summary);
      r.headers.push_back({"Location", "/api/runs/" + std::to_string(summary["id"].get<std::int64_t>())});
      return done(std::move(r));
    }
    throw method_not_allowed("GET, POST");
  }
  const std::int64_t id = parse_id(p[2], "run");
  if (p.size() == 3) {
    if (m == "GET") return reply(200, manager_.details(id));
    if (m == "PATCH") {
      const json body = parse_json(request.body);
      Fields f(body);
      const auto name = f.string("name", 1, 200);
      const auto tags = f.strings("tags", 32, 1, 64);
      const auto notes = f.string("notes", 0, 64 * 1024);
      const auto who = f.string("who", 1, 64);
      f.finish();
      return reply(200, manager_.annotate(id, name, tags, notes, who ? "operator:" + *who : request.origin));
    }
    if (m == "DELETE") {
      manager_.remove(id, request.origin);
      return reply(200, {{"deleted", id}});
    }
    throw method_not_allowed("GET, PATCH, DELETE");
  }
  const std::string& what = p[3];
  if (p.size() == 4 && (what == "start" || what == "pause" || what == "resume" || what == "stop")) {
    if (m != "POST") throw method_not_allowed("POST");
    const Command c = parse_command(request);
    if (what == "start") return reply(200, manager_.start(id, c.origin, c.reason));
    if (what == "resume") {
      Respond done = respond;  // respond stays ours until the command is queued
      manager_.resume(id, c.origin, c.reason, [done](json result, std::exception_ptr error) {
        done(error ? error_response(error) : json_response(200, result));
      });
      respond = nullptr;
      return;
    }
    if (what == "pause") return reply(202, manager_.pause(id, c.origin, c.reason));
    return reply(202, manager_.stop(id, c.origin, c.reason));
  }
  if (p.size() == 4 && what == "label") {
    if (m != "POST") throw method_not_allowed("POST");
    const json body = parse_json(request.body);
    Fields f(body);
    const core::Label label = parse_label_field(f);
    const auto who = f.string("who", 1, 64);
    f.finish();
    Respond done = respond;  // respond stays ours until the command is queued
    manager_.label(id, label, who ? "operator:" + *who : request.origin,
                   [done](json result, std::exception_ptr error) {
                     done(error ? error_response(error) : json_response(200, result));
                   });
    respond = nullptr;
    return;
  }
  if (what == "samples") {
    if (p.size() == 4) {
      if (m != "GET") throw method_not_allowed("GET");
      manager_.summary(id);  // 404 for an unknown run
      const std::int64_t from = query_integer(request.query, "from", 0, INT64_MAX).value_or(1);
      const std::int64_t limit = query_integer(request.query, "limit", 1, 1000).value_or(100);
      auto store = readers_->take();
      std::set<db::SampleId> corrected;
      for (const db::LabelCorrection& c : store->label_history(id)) corrected.insert(c.sample_id);
      json samples = json::array();
      json next = nullptr;
      for (const db::StoredSample& s : store->samples(id, from)) {
        if (static_cast<std::int64_t>(samples.size()) == limit) {
          next = s.iteration;
          break;
        }
        samples.push_back(sample_json(s, corrected));
      }
      return reply(200, {{"run", id}, {"samples", samples}, {"next", next}});
    }
    if (p.size() == 6 && p[5] == "label") {
      if (m != "POST") throw method_not_allowed("POST");
      const std::int64_t iteration = parse_id(p[4], "sample iteration");
      const json body = parse_json(request.body);
      Fields f(body);
      const core::Label label = parse_label_field(f);
      const auto who = f.string("who", 1, 64);
      const auto reason = f.string("reason", 0, 1000);
      f.finish();
      Respond done = respond;  // respond stays ours until the command is queued
      manager_.relabel(id, iteration, label, who ? "operator:" + *who : request.origin, reason.value_or(""),
                       [done](json result, std::exception_ptr error) {
                         done(error ? error_response(error) : json_response(200, result));
                       });
      respond = nullptr;
      return;
    }
    throw not_found("no API path " + request.path);
  }
  if (p.size() == 4 && what == "metrics") {
    if (m != "GET") throw method_not_allowed("GET");
    manager_.summary(id);
    const std::int64_t from = query_integer(request.query, "from", 0, INT64_MAX).value_or(1);
    const json rows = metrics_rows(id, from);
    return reply(200, {{"run", id}, {"rows", rows}});
  }
  if (p.size() == 4 && what == "events") {
    if (m != "GET") throw method_not_allowed("GET");
    manager_.summary(id);
    const std::int64_t after = query_integer(request.query, "after", 0, INT64_MAX).value_or(0);
    const json events = this->events(id, after);
    return reply(200, {{"run", id}, {"events", events}});
  }
  if (p.size() == 5 && what == "map") {
    if (m != "GET") throw method_not_allowed("GET");
    const auto stream = live::parse_map_stream(p[4]);
    if (!stream) throw not_found("no map \"" + p[4] + "\" (scene, relevance, choice or affordances)");
    const std::int64_t max_points = query_integer(request.query, "max_points", 1, kMaxPoints).value_or(kDefaultMaxPoints);
    auto format = request.query.count("format") ? request.query.at("format") : std::string("binary");
    if (format != "binary" && format != "json") throw invalid_field("format", "binary or json, got \"" + format + "\"");
    const auto maps = manager_.latest_maps(id);
    if (!maps) throw not_found("run " + std::to_string(id) + " has no map in this server yet");
    // The scene is the geometry (decimated to max_points), the other maps
    // the values per supervoxel of that scene (docs/api.md, "Map frames").
    const bool scene = *stream == live::MapStream::scene;
    if (format == "json") {
      if (!scene) return reply(200, maps->to_json(*stream));
      json j = maps->scene().to_json(static_cast<std::size_t>(max_points));
      j["target"] = maps->to_json(*stream)["target"];
      return reply(200, j);
    }
    ApiResponse r;
    r.content_type = "application/octet-stream";
    r.body = scene ? *maps->scene_frame(static_cast<std::size_t>(max_points)) : *maps->frame(*stream);
    Respond done = std::move(respond);
    respond = nullptr;
    return done(std::move(r));
  }
  if (p.size() == 4 && what == "export") {
    if (m != "GET") throw method_not_allowed("GET");
    manager_.summary(id);
    const std::string format = request.query.count("format") ? request.query.at("format") : std::string("json");
    auto store = readers_->take();
    if (format == "json") {
      json all = export_json(*store, id);
      all["run"]["summary"] = manager_.summary(id);
      return reply(200, all);
    }
    if (format == "csv") {
      ApiResponse r;
      r.content_type = "text/csv; charset=utf-8";
      r.body = export_samples_csv(*store, id);
      r.headers.push_back({"Content-Disposition", "attachment; filename=\"run-" + std::to_string(id) + "-samples.csv\""});
      Respond done = std::move(respond);
      respond = nullptr;
      return done(std::move(r));
    }
    throw invalid_field("format", "json or csv, got \"" + format + "\"");
  }
  throw not_found("no API path " + request.path);
}

}  // namespace affmap::server::api
