#include "server/net/access.h"

namespace affmap::server::net {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

bool same_secret(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

std::vector<std::string_view> split_list(std::string_view text, char separator) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(separator, start);
    if (end == std::string_view::npos) end = text.size();
    out.push_back(trim(text.substr(start, end - start)));
    start = end + 1;
  }
  return out;
}

std::string token_problem(const Credentials& c, std::string_view token, bool websocket) {
  bool presented = false;
  if (c.authorization) {
    presented = true;
    const std::string_view value = *c.authorization;
    if (value.substr(0, 7) == "Bearer " && same_secret(trim(value.substr(7)), token)) return "";
  }
  if (c.cookie) {
    for (std::string_view item : split_list(*c.cookie, ';')) {
      const std::size_t eq = item.find('=');
      if (eq == std::string_view::npos || trim(item.substr(0, eq)) != kTokenCookie) continue;
      presented = true;
      if (same_secret(trim(item.substr(eq + 1)), token)) return "";
    }
  }
  if (websocket && c.protocols) {
    for (std::string_view p : split_list(*c.protocols, ',')) {
      if (p.substr(0, kTokenProtocol.size()) != kTokenProtocol) continue;
      presented = true;
      if (same_secret(p.substr(kTokenProtocol.size()), token)) return "";
    }
  }
  return presented ? "the token is wrong"
                   : "no token: send Authorization: Bearer <token>, the affmap_token cookie (open "
                     "/?token=<token>), or for /ws the subprotocol affmap.token.<token>";
}

bool offers_protocol(std::string_view protocols) {
  for (std::string_view p : split_list(protocols, ',')) {
    if (p == kProtocol) return true;
  }
  return false;
}

bool foreign_origin(std::optional<std::string_view> origin, std::optional<std::string_view> host) {
  if (!origin) return false;  // not a browser
  if (!host) return true;
  const std::string h(*host);
  return *origin != "http://" + h && *origin != "https://" + h;
}

}  // namespace affmap::server::net
