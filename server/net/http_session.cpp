#include "server/net/http_session.h"

#include "server/net/ws_session.h"

#include <string>
#include <string_view>

namespace affmap::server::net {

namespace {

/// `query` without its `token=…` parameters, as it was written otherwise
/// (the page's own options, such as `renderer=canvas`, survive the redirect).
std::string query_without_token(std::string_view query) {
  std::string rest;
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view part = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    if (part.empty() || part == "token" || part.rfind("token=", 0) == 0) continue;
    if (!rest.empty()) rest += '&';
    rest += part;
  }
  return rest;
}

}  // namespace

void HttpSession::do_read() {
  parser_.emplace();
  parser_->body_limit(server_.options.max_body_bytes);
  parser_->header_limit(16 * 1024);
  stream_.expires_after(std::chrono::seconds(60));
  http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
}

void HttpSession::on_read(beast::error_code ec, std::size_t) {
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

void HttpSession::upgrade(Request req) {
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

void HttpSession::handle(Request req) {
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
        // The token moves from the address into a cookie, then the page reloads without it
        // (and with the rest of its query).
        Response res{http::status::found, version};
        res.set(http::field::server, "affmap");
        res.set(http::field::cache_control, "no-store");
        res.set("Referrer-Policy", "no-referrer");
        if (same_secret(token->second, server_.options.token)) {
          const std::string rest = query_without_token(query);
          res.set(http::field::location, rest.empty() ? "/" : "/?" + rest);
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

void HttpSession::handle_api(Request req, const std::string& raw_path, const std::string& query) {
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

void HttpSession::send(Response res, bool close_after) {
  if (close_after) res.keep_alive(false);
  auto sp = std::make_shared<Response>(std::move(res));
  response_ = sp;
  http::async_write(stream_, *sp, [self = shared_from_this(), sp](beast::error_code ec, std::size_t) {
    self->response_.reset();
    if (ec || !sp->keep_alive()) return self->close();
    self->do_read();
  });
}

void HttpSession::close() {
  beast::error_code ec;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
}

}  // namespace affmap::server::net
