#pragma once
/// @file
/// Checking JSON input against its expected shape: every request body and
/// WebSocket message goes through it, so that each mistake is a 400 naming
/// the field (with its path) and nothing half-valid reaches a run.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace affmap::server::api {

/// Parses a body or message. Empty text is {} when allow_empty.
/// @throw ApiError 400 "malformed JSON" with the parser's position
nlohmann::json parse_json(std::string_view text, bool allow_empty = false);

/// The fields of one JSON object, read with their expected types. Every
/// getter marks its key as known; finish() rejects the keys nobody asked for.
class Fields {
 public:
  /// @param path the object's path for messages ("" for the body itself)
  /// @throw ApiError 400 when `value` is not an object
  explicit Fields(const nlohmann::json& value, std::string path = "");

  /// @throw ApiError 400 naming the field on a wrong type or length
  std::optional<std::string> string(const std::string& key, std::size_t min_length = 0,
                                    std::size_t max_length = 1 << 20);
  std::optional<bool> boolean(const std::string& key);
  std::optional<std::int64_t> integer(const std::string& key, std::int64_t min, std::int64_t max);
  /// An array of strings, each of [min_length, max_length] characters.
  std::optional<std::vector<std::string>> strings(const std::string& key, std::size_t max_items,
                                                  std::size_t min_length, std::size_t max_length);
  /// A nested object, unchecked (nullptr when absent). @throw when not an object
  const nlohmann::json* object(const std::string& key);
  /// Any value (nullptr when absent).
  const nlohmann::json* any(const std::string& key);
  /// A string among `choices`. @throw naming the field and the choices
  std::optional<std::string> choice(const std::string& key, const std::vector<std::string>& choices);

  /// @throw ApiError 400 naming the first key no getter asked for
  void finish() const;

  /// The path of a key, for messages: "config.seed", "streams[2]".
  std::string path_of(const std::string& key) const;

 private:
  const nlohmann::json& value_;
  std::string path_;
  std::set<std::string> known_;
};

/// The JSON type of a value as messages name it ("a string", "null"...).
std::string type_name(const nlohmann::json& value);

/// A query-string integer (?from=12).
/// @throw ApiError 400 naming the parameter when not an integer in [min, max]
std::optional<std::int64_t> query_integer(const std::map<std::string, std::string>& query,
                                          const std::string& key, std::int64_t min, std::int64_t max);

/// Splits "a=1&b=x%20y" into decoded pairs (the last of a repeated key wins).
/// @throw ApiError 400 on a malformed percent escape
std::map<std::string, std::string> parse_query(std::string_view query);

/// Decodes %XX escapes ('+' stays '+'; paths do not use it for spaces).
/// @return nullopt on a malformed escape or a decoded NUL
std::optional<std::string> percent_decode(std::string_view text, bool plus_is_space = false);

}  // namespace affmap::server::api
