#pragma once
/// @file
/// The HTTP/JSON API of docs/api.md, without sockets: a request in, a
/// response out (through a callback, since some commands complete on a run's
/// worker). The network layer checks the token and limits before calling it;
/// tests and the fuzz target call it directly.

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "db/store.h"
#include "server/live/run_manager.h"

namespace affmap::server::api {

struct ApiRequest {
  std::string method;  ///< "GET", "POST", ...
  /// The decoded path, without the query ("/api/runs/3").
  std::string path;
  std::map<std::string, std::string> query;
  std::string body;
  /// Who asks, for events ("operator" unless the body names someone).
  std::string origin = "operator";
};

struct ApiResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

using Respond = std::function<void(ApiResponse)>;

/// A JSON response (the error body for an ApiError).
ApiResponse json_response(int status, const nlohmann::json& body);
ApiResponse error_response(const std::exception_ptr& error);

class Api {
 public:
  /// @param manager the runs (outlives this)
  /// @param version, revision for /api/health
  Api(live::RunManager& manager, std::string version, std::string revision);

  /// Answers a request under /api/. `respond` is called exactly once, on
  /// this thread or on a run's worker. Never throws.
  void handle(const ApiRequest& request, Respond respond);

  /// Metric rows of iterations ≥ from, as GET /api/runs/{id}/metrics gives them.
  /// @throw ApiError 404
  nlohmann::json metrics_rows(std::int64_t id, std::int64_t from);
  /// Events with id > after, as GET /api/runs/{id}/events gives them.
  /// @throw ApiError 404
  nlohmann::json events(std::int64_t id, std::int64_t after);

 private:
  class Readers;
  void route(const ApiRequest& request, Respond& respond);

  live::RunManager& manager_;
  std::string version_, revision_;
  std::shared_ptr<Readers> readers_;
  double started_ = 0;
};

}  // namespace affmap::server::api
