#include "server/net/http_server.h"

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
#include "server/net/access.h"
#include "server/net/static_files.h"

namespace affmap::server::net {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using nlohmann::json;

namespace {

std::string random_hex(std::size_t bytes) {
  std::random_device device;
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < bytes; ++i) {
    const unsigned v = device() & 0xFFu;
    out += digits[v >> 4];
    out += digits[v & 15];
  }
  return out;
}

using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

std::optional<std::string_view> header(const Request& req, http::field field) {
  auto it = req.find(field);
  if (it == req.end()) return std::nullopt;
  return std::string_view(it->value().data(), it->value().size());
}

std::string token_problem(const Request& req, const std::string& token, bool websocket) {
  return net::token_problem({header(req, http::field::authorization), header(req, http::field::cookie),
                             header(req, http::field::sec_websocket_protocol)},
                            token, websocket);
}

bool offers_protocol(const Request& req) {
  const auto protocols = header(req, http::field::sec_websocket_protocol);
  return protocols && net::offers_protocol(*protocols);
}

bool foreign_origin(const Request& req) {
  return net::foreign_origin(header(req, http::field::origin), header(req, http::field::host));
}

Response make_response(const Request& req, const api::ApiResponse& r) {
  Response res{static_cast<http::status>(r.status), req.version()};
  res.set(http::field::server, "affmap");
  res.set(http::field::content_type, r.content_type);
  res.set(http::field::cache_control, "no-store");
  res.set("X-Content-Type-Options", "nosniff");
  for (const auto& [name, value] : r.headers) res.set(name, value);
  res.keep_alive(req.keep_alive());
  res.body() = r.body;
  res.prepare_payload();
  return res;
}

Response error_response(unsigned version, bool keep_alive, int status, const std::string& error,
                        const json& detail) {
  Response res{static_cast<http::status>(status), version};
  res.set(http::field::server, "affmap");
  res.set(http::field::content_type, "application/json");
  res.set(http::field::cache_control, "no-store");
  res.keep_alive(keep_alive);
  res.body() = json{{"error", error}, {"detail", detail}}.dump();
  res.prepare_payload();
  return res;
}

}  // namespace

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

  std::mutex sessions_mutex;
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

// ---- WebSocket session --------------------------------------------------------

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, HttpServer::Impl& server)
      : ws_(std::move(socket)), server_(server), session_id_(random_hex(4)), close_timer_(ws_.get_executor()) {}

  void accept(Request req) {
    websocket::stream_base::timeout timeout{};
    timeout.handshake_timeout = std::chrono::seconds(30);
    timeout.idle_timeout = std::chrono::milliseconds(static_cast<long>(server_.options.idle_timeout_s * 1000));
    timeout.keep_alive_pings = true;
    ws_.set_option(timeout);
    const bool protocol = offers_protocol(req);
    ws_.set_option(websocket::stream_base::decorator([protocol](websocket::response_type& res) {
      res.set(http::field::server, "affmap");
      if (protocol) res.set(http::field::sec_websocket_protocol, std::string(kProtocol));
    }));
    ws_.read_message_max(server_.options.max_message_bytes);
    ws_.async_accept(req, beast::bind_front_handler(&WsSession::on_accept, shared_from_this()));
  }

  // Called from any thread: hops onto the session's strand.
  template <typename F>
  void post(F&& f) {
    asio::post(ws_.get_executor(), [self = shared_from_this(), f = std::forward<F>(f)]() mutable { f(*self); });
  }

  void on_state(std::int64_t run, const std::shared_ptr<const std::string>& message, bool to_everyone) {
    if (to_everyone || subscribed(run, "state")) send_text(message);
  }

  void on_metrics(std::int64_t run, const json& rows) {
    auto it = subs_.find(run);
    if (it == subs_.end() || !it->second.streams.count("metrics")) return;
    json fresh = json::array();
    for (const json& row : rows) {
      const std::int64_t i = row.value("iteration", std::int64_t{0});
      if (i > it->second.last_metrics) {
        fresh.push_back(row);
        it->second.last_metrics = i;
      }
    }
    if (!fresh.empty()) send_json({{"op", "metrics"}, {"run", run}, {"rows", fresh}});
  }

  void on_events(std::int64_t run, const json& events) {
    auto it = subs_.find(run);
    if (it == subs_.end() || !it->second.streams.count("events")) return;
    json fresh = json::array();
    for (const json& e : events) {
      const std::int64_t id = e.value("id", std::int64_t{0});
      if (id > it->second.last_event) {
        fresh.push_back(e);
        it->second.last_event = id;
      }
    }
    if (!fresh.empty()) send_json({{"op", "events"}, {"run", run}, {"events", fresh}});
  }

  void on_maps(std::int64_t run, const std::shared_ptr<const live::MapSource>& maps) {
    auto it = subs_.find(run);
    if (it == subs_.end() || closing_) return;
    bool any = false;
    for (live::MapStream s : live::kMapStreams) {
      if (!it->second.streams.count(std::string(live::to_string(s)))) continue;
      maps_[{run, static_cast<int>(s)}] = maps->frame(s, static_cast<std::size_t>(it->second.max_points));
      any = true;
    }
    if (any) write_next();
  }

  void send_json(const json& message) {
    send_text(std::make_shared<const std::string>(message.dump(-1, ' ', false, json::error_handler_t::replace)));
  }

  void send_text(std::shared_ptr<const std::string> text) {
    if (closing_) return;
    if (control_bytes_ + text->size() > server_.options.control_backlog_bytes) {
      close_slow();
      return;
    }
    control_bytes_ += text->size();
    control_.push_back(std::move(text));
    write_next();
  }

  void shutdown() {
    if (closing_) return;
    closing_ = true;
    control_.clear();
    maps_.clear();
    ws_.async_close(websocket::close_reason(websocket::close_code::going_away, "the server stops"),
                    [self = shared_from_this()](beast::error_code) {});
    arm_close_timer();
  }

 private:
  struct Subscription {
    std::set<std::string> streams;
    std::int64_t max_points = api::kDefaultMaxPoints;
    std::int64_t last_metrics = 0;
    std::int64_t last_event = 0;
  };

  bool subscribed(std::int64_t run, const std::string& stream) const {
    auto it = subs_.find(run);
    return it != subs_.end() && it->second.streams.count(stream);
  }

  void on_accept(beast::error_code ec) {
    if (ec) return;
    server_.add_session(shared_from_this());
    json runs = json::array();
    for (const json& s : server_.manager->summaries()) runs.push_back(s);
    send_json({{"op", "hello"},
               {"version", server_.options.version},
               {"session", session_id_},
               {"runs", runs},
               {"streams", api::kStreams},
               {"limits", {{"max_message_bytes", server_.options.max_message_bytes},
                           {"max_points", api::kMaxPoints},
                           {"control_backlog_bytes", server_.options.control_backlog_bytes}}}});
    do_read();
  }

  void do_read() {
    ws_.async_read(read_buffer_, beast::bind_front_handler(&WsSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec) {
      if (ec == websocket::error::message_too_big) {
        // Beast has already failed the connection with close code 1009.
        spdlog::debug("ws {}: message over {} bytes: closed", session_id_, server_.options.max_message_bytes);
      }
      closing_ = true;
      return;
    }
    if (!ws_.got_text()) {
      read_buffer_.consume(read_buffer_.size());
      closing_ = true;
      control_.clear();
      maps_.clear();
      ws_.async_close(websocket::close_reason(websocket::close_code::unknown_data, "binary messages are not accepted"),
                      [self = shared_from_this()](beast::error_code) {});
      arm_close_timer();
      return;
    }
    const std::string text = beast::buffers_to_string(read_buffer_.data());
    read_buffer_.consume(read_buffer_.size());
    handle(text);
    if (!closing_) do_read();
  }

  void handle(const std::string& text) {
    try {
      const api::ClientMessage message = api::parse_client_message(text);
      if (const auto* ack = std::get_if<api::Ack>(&message)) {
        maps_unacked_ = maps_unacked_ > ack->maps ? maps_unacked_ - ack->maps : 0;
        write_next();
      } else if (const auto* ping = std::get_if<api::Ping>(&message)) {
        send_json({{"op", "pong"}, {"id", ping->id}});
      } else if (const auto* u = std::get_if<api::Unsubscribe>(&message)) {
        auto it = subs_.find(u->run);
        if (it != subs_.end()) {
          if (u->streams) {
            for (const auto& s : *u->streams) it->second.streams.erase(s);
          }
          if (!u->streams || it->second.streams.empty()) subs_.erase(it);
        }
        for (auto m = maps_.begin(); m != maps_.end();) {
          m = m->first.first == u->run && !subscribed(u->run, std::string(live::to_string(static_cast<live::MapStream>(m->first.second))))
                  ? maps_.erase(m)
                  : std::next(m);
        }
        send_json({{"op", "unsubscribed"}, {"run", u->run}});
      } else {
        subscribe(std::get<api::Subscribe>(message));
      }
    } catch (const api::ApiError& e) {
      send_json({{"op", "error"}, {"error", e.error()}, {"detail", e.detail()}});
    } catch (const live::CommandError& e) {
      send_json({{"op", "error"}, {"error", e.error()}, {"detail", e.detail()}});
    } catch (const std::exception& e) {
      send_json({{"op", "error"}, {"error", "internal error"}, {"detail", e.what()}});
    }
  }

  void subscribe(const api::Subscribe& s) {
    const json summary = server_.manager->summary(s.run);  // 404 for an unknown run
    Subscription& sub = subs_[s.run];
    sub.streams = s.streams;
    sub.max_points = s.max_points;
    sub.last_metrics = s.metrics_from > 0 ? s.metrics_from - 1 : 0;
    sub.last_event = s.events_after;
    if (s.map_window) {
      map_window_ = *s.map_window;
      maps_unacked_ = 0;  // a new window starts afresh (a reconnecting page's subscribe)
    }
    send_json({{"op", "subscribed"}, {"run", s.run}, {"streams", s.streams}, {"max_points", s.max_points}});
    if (sub.streams.count("state")) send_json({{"op", "state"}, {"run", s.run}, {"state", summary}});
    if (sub.streams.count("metrics")) on_metrics(s.run, server_.api->metrics_rows(s.run, sub.last_metrics + 1));
    if (sub.streams.count("events")) on_events(s.run, server_.api->events(s.run, sub.last_event));
    if (auto maps = server_.manager->latest_maps(s.run)) on_maps(s.run, maps);
  }

  void write_next() {
    if (writing_ || closing_) return;
    if (!control_.empty()) {
      in_flight_ = std::move(control_.front());
      control_.pop_front();
      control_bytes_ -= in_flight_->size();
      ws_.text(true);
    } else if (!maps_.empty() && (map_window_ == 0 || maps_unacked_ < map_window_)) {
      // Round robin over the slots: the one after the last sent.
      auto it = maps_.upper_bound(last_map_);
      if (it == maps_.end()) it = maps_.begin();
      last_map_ = it->first;
      in_flight_ = std::move(it->second);
      maps_.erase(it);
      ++maps_unacked_;
      ws_.binary(true);
    } else {
      return;
    }
    writing_ = true;
    ws_.async_write(asio::buffer(*in_flight_), beast::bind_front_handler(&WsSession::on_write, shared_from_this()));
  }

  void on_write(beast::error_code ec, std::size_t) {
    writing_ = false;
    in_flight_.reset();
    if (ec) {
      closing_ = true;
      return;
    }
    write_next();
  }

  void close_slow() {
    spdlog::warn("ws {}: over {} bytes of unsent control messages: disconnected", session_id_,
                 server_.options.control_backlog_bytes);
    closing_ = true;
    control_.clear();
    maps_.clear();
    ws_.async_close(websocket::close_reason(static_cast<websocket::close_code>(4000),
                                            "too slow: over " + std::to_string(server_.options.control_backlog_bytes) +
                                                " bytes of control messages unsent"),
                    [self = shared_from_this()](beast::error_code) {});
    arm_close_timer();
  }

  // A peer that reads nothing never lets the close frame out: the socket
  // is closed after a grace period.
  void arm_close_timer() {
    close_timer_.expires_after(std::chrono::seconds(3));
    close_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      beast::error_code ignored;
      beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
      beast::get_lowest_layer(self->ws_).close();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  HttpServer::Impl& server_;
  std::string session_id_;
  asio::steady_timer close_timer_;
  beast::flat_buffer read_buffer_;
  std::map<std::int64_t, Subscription> subs_;
  std::deque<std::shared_ptr<const std::string>> control_;
  std::size_t control_bytes_ = 0;
  std::map<std::pair<std::int64_t, int>, std::shared_ptr<const std::string>> maps_;
  std::pair<std::int64_t, int> last_map_{0, 0};
  std::shared_ptr<const std::string> in_flight_;
  bool writing_ = false, closing_ = false;
  /// Flow control of maps (Subscribe::map_window; 0: none).
  std::int64_t map_window_ = 0, maps_unacked_ = 0;
};

// ---- HTTP session ----------------------------------------------------------------

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, HttpServer::Impl& server) : stream_(std::move(socket)), server_(server) {}

  void run() { asio::dispatch(stream_.get_executor(), beast::bind_front_handler(&HttpSession::do_read, shared_from_this())); }

 private:
  void do_read() {
    parser_.emplace();
    parser_->body_limit(server_.options.max_body_bytes);
    parser_->header_limit(16 * 1024);
    stream_.expires_after(std::chrono::seconds(60));
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream || ec == asio::error::operation_aborted || ec == beast::error::timeout ||
        ec == asio::error::connection_reset || ec == asio::error::eof) {
      return close();
    }
    if (ec == http::error::body_limit) {
      return send(error_response(11, false, 413, "too large",
                                 "the body is over " + std::to_string(server_.options.max_body_bytes) + " bytes"),
                  true);
    }
    if (ec == http::error::header_limit) {
      return send(error_response(11, false, 431, "headers too large", "the headers are over 16 KiB"), true);
    }
    if (ec) return send(error_response(11, false, 400, "malformed HTTP request", ec.message()), true);
    Request req = parser_->release();
    if (websocket::is_upgrade(req)) return upgrade(std::move(req));
    handle(std::move(req));
  }

  void upgrade(Request req) {
    const std::string target(req.target());
    if (target != "/ws" && target.rfind("/ws?", 0) != 0) {
      return send(error_response(req.version(), false, 404, "not found", "the WebSocket is at /ws"), true);
    }
    const std::string problem = token_problem(req, server_.options.token, true);
    if (!problem.empty()) return send(error_response(req.version(), false, 401, "unauthorized", problem), true);
    if (foreign_origin(req)) {
      return send(error_response(req.version(), false, 403, "forbidden", "the page's origin is not this server"), true);
    }
    stream_.expires_never();
    std::make_shared<WsSession>(stream_.release_socket(), server_)->accept(std::move(req));
  }

  void handle(Request req) {
    const std::string target(req.target());
    const std::size_t q = target.find('?');
    const std::string raw_path = target.substr(0, q);
    const std::string query = q == std::string::npos ? "" : target.substr(q + 1);
    const bool keep = req.keep_alive();
    const unsigned version = req.version();
    try {
      if (raw_path == "/api" || raw_path.rfind("/api/", 0) == 0) return handle_api(std::move(req), raw_path, query);
      if (req.method() != http::verb::get && req.method() != http::verb::head) {
        Response res = error_response(version, keep, 405, "method not allowed", "static files take GET and HEAD");
        res.set(http::field::allow, "GET, HEAD");
        return send(std::move(res), false);
      }
      if (raw_path == "/" && !query.empty()) {
        const auto params = api::parse_query(query);
        auto token = params.find("token");
        if (token != params.end()) {
          // The token moves from the address into a cookie, then the page reloads without it.
          Response res{http::status::found, version};
          res.set(http::field::server, "affmap");
          res.set(http::field::cache_control, "no-store");
          res.set("Referrer-Policy", "no-referrer");
          if (same_secret(token->second, server_.options.token)) {
            res.set(http::field::location, "/");
            res.set(http::field::set_cookie, std::string(kTokenCookie) + "=" + server_.options.token +
                                                  "; Path=/; HttpOnly; SameSite=Strict");
          } else {
            res.set(http::field::location, "/#token-rejected");
          }
          res.keep_alive(keep);
          res.prepare_payload();
          return send(std::move(res), false);
        }
      }
      const auto file = server_.files.get(raw_path);
      if (!file) return send(error_response(version, keep, 404, "not found", "no file " + raw_path), false);
      Response res{http::status::ok, version};
      res.set(http::field::server, "affmap");
      res.set(http::field::content_type, file->content_type);
      res.set(http::field::cache_control, "no-cache");
      res.set(http::field::etag, file->etag);
      res.set("Referrer-Policy", "no-referrer");
      res.set("X-Content-Type-Options", "nosniff");
      res.keep_alive(keep);
      auto match = req.find(http::field::if_none_match);
      if (match != req.end() && match->value() == file->etag) {
        res.result(http::status::not_modified);
        return send(std::move(res), false);
      }
      if (req.method() == http::verb::head) {
        res.content_length(file->body->size());
      } else {
        res.body() = *file->body;
        res.prepare_payload();
      }
      return send(std::move(res), false);
    } catch (const api::ApiError& e) {
      return send(error_response(version, keep, e.status(), e.error(), e.detail()), false);
    } catch (const std::exception& e) {
      spdlog::error("answering {}: {}", target, e.what());
      return send(error_response(version, keep, 500, "internal error", e.what()), false);
    }
  }

  void handle_api(Request req, const std::string& raw_path, const std::string& query) {
    const std::string problem = token_problem(req, server_.options.token, false);
    if (!problem.empty()) {
      return send(error_response(req.version(), req.keep_alive(), 401, "unauthorized", problem), false);
    }
    api::ApiRequest request;
    request.method = std::string(req.method_string());
    const auto path = api::percent_decode(raw_path);
    if (!path) {
      return send(error_response(req.version(), req.keep_alive(), 400, "malformed path", "bad percent escape"), false);
    }
    request.path = *path;
    request.query = api::parse_query(query);
    request.body = std::move(req.body());
    auto shared_req = std::make_shared<Request>(std::move(req));
    server_.api->handle(request, [self = shared_from_this(), shared_req](api::ApiResponse r) {
      // May run on a run's worker thread: back onto this session's strand.
      asio::post(self->stream_.get_executor(), [self, shared_req, r = std::move(r)] {
        self->send(make_response(*shared_req, r), false);
      });
    });
  }

  void send(Response res, bool close_after) {
    if (close_after) res.keep_alive(false);
    auto sp = std::make_shared<Response>(std::move(res));
    response_ = sp;
    http::async_write(stream_, *sp, [self = shared_from_this(), sp](beast::error_code ec, std::size_t) {
      self->response_.reset();
      if (ec || !sp->keep_alive()) return self->close();
      self->do_read();
    });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  HttpServer::Impl& server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<Response> response_;
};

void HttpServer::Impl::do_accept() {
  acceptor.async_accept(asio::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (stopping) return;
    if (!ec) {
      std::make_shared<HttpSession>(std::move(socket), *this)->run();
    } else if (ec != asio::error::operation_aborted) {
      spdlog::warn("accept: {}", ec.message());
    }
    do_accept();
  });
}

// ---- the server -----------------------------------------------------------------------

HttpServer::HttpServer(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  if (impl_->options.token.empty()) throw Error("the server needs a token");
  if (impl_->options.threads < 1 || impl_->options.threads > 64) {
    throw Error("threads must be in [1, 64], got " + std::to_string(impl_->options.threads));
  }
}

HttpServer::~HttpServer() {
  stop();
  for (auto& t : impl_->threads) {
    if (t.joinable()) t.join();
  }
}

void HttpServer::listen(live::RunManager& manager, api::Api& api) {
  impl_->manager = &manager;
  impl_->api = &api;
  beast::error_code ec;
  const auto address = asio::ip::make_address(impl_->options.bind, ec);
  if (ec) throw Error("--bind: \"" + impl_->options.bind + "\" is not an IP address");
  const tcp::endpoint endpoint(address, impl_->options.port);
  impl_->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(endpoint, ec);
  if (!ec) impl_->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    throw Error("cannot listen on " + impl_->options.bind + ":" + std::to_string(impl_->options.port) + ": " +
                ec.message());
  }
  impl_->do_accept();
}

std::uint16_t HttpServer::port() const { return impl_->acceptor.local_endpoint().port(); }

void HttpServer::run(bool handle_signals) {
  std::unique_ptr<asio::signal_set> signals;
  if (handle_signals) {
    signals = std::make_unique<asio::signal_set>(impl_->ioc, SIGINT, SIGTERM);
    signals->async_wait([this](beast::error_code ec, int signal) {
      if (ec) return;
      spdlog::info("signal {}: stopping (live runs end their current iteration)", signal);
      stop();
    });
  }
  for (int i = 1; i < impl_->options.threads; ++i) impl_->threads.emplace_back([this] { impl_->ioc.run(); });
  impl_->ioc.run();
  for (auto& t : impl_->threads) {
    if (t.joinable()) t.join();
  }
  impl_->threads.clear();
}

void HttpServer::stop() {
  if (impl_->stopping.exchange(true)) return;
  asio::post(impl_->ioc, [this] {
    beast::error_code ec;
    impl_->acceptor.close(ec);
    for (auto& s : impl_->live_sessions()) s->post([](WsSession& session) { session.shutdown(); });
    // Let the close frames leave, then end the loop.
    auto timer = std::make_shared<asio::steady_timer>(impl_->ioc, std::chrono::milliseconds(300));
    timer->async_wait([this, timer](beast::error_code) { impl_->ioc.stop(); });
  });
}

void HttpServer::state(std::int64_t run, const json& summary, bool to_everyone) {
  auto message = std::make_shared<const std::string>(
      json{{"op", "state"}, {"run", run}, {"state", summary}}.dump(-1, ' ', false, json::error_handler_t::replace));
  for (auto& s : impl_->live_sessions()) {
    s->post([run, message, to_everyone](WsSession& session) { session.on_state(run, message, to_everyone); });
  }
}

void HttpServer::metrics(std::int64_t run, const json& rows) {
  for (auto& s : impl_->live_sessions()) s->post([run, rows](WsSession& session) { session.on_metrics(run, rows); });
}

void HttpServer::events(std::int64_t run, const json& events) {
  for (auto& s : impl_->live_sessions()) {
    s->post([run, events](WsSession& session) { session.on_events(run, events); });
  }
}

void HttpServer::maps(std::int64_t run, const std::shared_ptr<const live::MapSource>& maps) {
  for (auto& s : impl_->live_sessions()) s->post([run, maps](WsSession& session) { session.on_maps(run, maps); });
}

void HttpServer::broadcast(const json& message) {
  auto text = std::make_shared<const std::string>(message.dump(-1, ' ', false, json::error_handler_t::replace));
  for (auto& s : impl_->live_sessions()) s->post([text](WsSession& session) { session.send_text(text); });
}

}  // namespace affmap::server::net
