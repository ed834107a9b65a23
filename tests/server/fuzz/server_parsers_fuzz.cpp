// libFuzzer target: every parser the server runs on untrusted bytes.
// The first byte picks the parser, the rest is its input:
//   0  a WebSocket client message (parse_client_message)
//   1  an HTTP request (Beast's parser, then our path, query and token checks)
//   2  a static-file path under a small web root
//   3  a JSON body through the field checker (as the API's bodies)
// Any exception other than the documented ApiError, any crash, leak or
// undefined behaviour is a finding. Built and run by scripts/fuzz.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "server/api/api_error.h"
#include "server/api/json_input.h"
#include "server/api/ws_messages.h"
#include "server/net/access.h"
#include "server/net/static_files.h"

namespace {

namespace api = affmap::server::api;
namespace net = affmap::server::net;
namespace http = boost::beast::http;

net::StaticFiles& web_root() {
  static net::StaticFiles* files = [] {
    const auto root = std::filesystem::temp_directory_path() / "affmap-fuzz-web";
    std::filesystem::create_directories(root / "js");
    std::ofstream(root / "index.html") << "<!doctype html>";
    std::ofstream(root / "js" / "app.js") << "export {};";
    return new net::StaticFiles(root.string());
  }();
  return *files;
}

void http_request(std::string_view text) {
  http::request_parser<http::string_body> parser;
  parser.body_limit(1 << 16);
  parser.header_limit(1 << 14);
  boost::beast::error_code ec;
  parser.eager(true);
  parser.put(boost::asio::buffer(text.data(), text.size()), ec);
  if (ec || !parser.is_header_done()) return;
  const auto& req = parser.get();
  const std::string target(req.target());
  const std::size_t q = target.find('?');
  (void)api::percent_decode(target.substr(0, q));
  if (q != std::string::npos) (void)api::parse_query(target.substr(q + 1));
  auto value = [&](http::field f) -> std::optional<std::string_view> {
    auto it = req.find(f);
    if (it == req.end()) return std::nullopt;
    return std::string_view(it->value().data(), it->value().size());
  };
  (void)net::token_problem({value(http::field::authorization), value(http::field::cookie),
                            value(http::field::sec_websocket_protocol)},
                           "0123456789abcdef", true);
  if (auto p = value(http::field::sec_websocket_protocol)) (void)net::offers_protocol(*p);
  (void)net::foreign_origin(value(http::field::origin), value(http::field::host));
}

void json_body(std::string_view text) {
  const nlohmann::json body = api::parse_json(text, true);
  api::Fields f(body);
  (void)f.string("name", 1, 200);
  (void)f.strings("tags", 32, 1, 64);
  (void)f.integer("seed", 0, 1000);
  (void)f.boolean("start");
  (void)f.choice("label", {"effect", "no_effect"});
  if (const nlohmann::json* config = f.object("config")) {
    api::Fields c(*config, "config");
    (void)c.integer("iterations", 1, 100000);
    c.finish();
  }
  f.finish();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view input(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 4) {
      case 0: (void)api::parse_client_message(input); break;
      case 1: http_request(input); break;
      case 2: {
        auto file = web_root().get(input);
        if (file && file->body->empty() && file->content_type.empty()) __builtin_trap();
        break;
      }
      default: json_body(input); break;
    }
  } catch (const api::ApiError& e) {
    if (e.status() != 400) __builtin_trap();  // bad input is a 400, nothing else
  }
  return 0;
}
