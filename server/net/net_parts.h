#pragma once
/// @file
/// The network side's shared parts (server/net only): Beast's names, the
/// request helpers, and the server's state that the listener and the
/// sessions share.

#include <algorithm>
#include <atomic>
#include <deque>
#include <map>
#include <random>
#include <set>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "engine/core/error.h"
#include "server/api/api.h"
#include "server/api/api_error.h"
#include "server/api/json_input.h"
#include "server/api/ws_messages.h"
#include "server/live/run_manager.h"
#include "server/net/http_server.h"
#include "server/net/access.h"
#include "server/net/static_files.h"


namespace affmap::server::net {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using nlohmann::json;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

/// Random lowercase hex digits (ids of sessions).
std::string random_hex(std::size_t bytes);
/// A request header's value, if present.
std::optional<std::string_view> header(const Request& req, http::field field);
/// Why the request is not authorised ("" when it is).
std::string token_problem(const Request& req, const std::string& token, bool websocket);
/// Whether the WebSocket upgrade offers the API's subprotocol.
bool offers_protocol(const Request& req);
/// Whether the request comes from a page of another origin.
bool foreign_origin(const Request& req);
/// The HTTP response of an API answer.
Response make_response(const Request& req, const api::ApiResponse& r);
/// A JSON error response {"error", "detail"}.
Response error_response(unsigned version, bool keep_alive, int status, const std::string& error,
                        const json& detail);

class WsSession;

struct HttpServer::Impl {
  ServerOptions options;
  asio::io_context ioc;
  tcp::acceptor acceptor{ioc};
  live::RunManager* manager = nullptr;
  api::Api* api = nullptr;
  StaticFiles files;
  std::vector<std::thread> threads;
  std::atomic<bool> stopping{false};

  std::mutex sessions_mutex;  // guards sessions (accepting and broadcasting threads)
  std::vector<std::weak_ptr<WsSession>> sessions;

  explicit Impl(ServerOptions o) : options(std::move(o)), files(options.web_root) {}

  std::vector<std::shared_ptr<WsSession>> live_sessions() {
    std::lock_guard<std::mutex> lock(sessions_mutex);
    std::vector<std::shared_ptr<WsSession>> out;
    auto keep = sessions.begin();
    for (auto& w : sessions) {
      if (auto s = w.lock()) {
        out.push_back(std::move(s));
        *keep++ = w;
      }
    }
    sessions.erase(keep, sessions.end());
    return out;
  }

  void add_session(const std::shared_ptr<WsSession>& s) {
    std::lock_guard<std::mutex> lock(sessions_mutex);
    sessions.push_back(s);
  }

  void do_accept();
};

}  // namespace affmap::server::net
