#include "server/net/net_parts.h"

namespace affmap::server::net {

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

}  // namespace affmap::server::net
