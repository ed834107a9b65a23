#pragma once
/// @file
/// Who may call: the token check of every API call and WebSocket upgrade
/// (docs/api.md, "Access"), on the raw header values.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace affmap::server::net {

/// The WebSocket subprotocol the server speaks, and the prefix of the one
/// that carries the token.
inline constexpr std::string_view kProtocol = "affmap.v1";
inline constexpr std::string_view kTokenProtocol = "affmap.token.";
inline constexpr std::string_view kTokenCookie = "affmap_token";

/// The headers that may carry a token (absent: nullopt).
struct Credentials {
  std::optional<std::string_view> authorization, cookie, protocols;
};

/// Why the request carries no valid token, or "" when it does. The
/// subprotocol counts only for a WebSocket upgrade.
std::string token_problem(const Credentials& credentials, std::string_view token, bool websocket);

/// Whether a Sec-WebSocket-Protocol list offers affmap.v1.
bool offers_protocol(std::string_view protocols);

/// Whether a browser's Origin is another site than Host (a WebSocket opened
/// by a foreign page would carry the cookie along).
bool foreign_origin(std::optional<std::string_view> origin, std::optional<std::string_view> host);

/// Equality in time independent of where the strings differ.
bool same_secret(std::string_view a, std::string_view b);

/// The trimmed items of a list separated by `separator`.
std::vector<std::string_view> split_list(std::string_view text, char separator);

}  // namespace affmap::server::net
