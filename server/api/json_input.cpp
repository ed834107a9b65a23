#include "server/api/json_input.h"

#include <algorithm>
#include <limits>

#include "server/api/api_error.h"

namespace affmap::server::api {

nlohmann::json parse_json(std::string_view text, bool allow_empty) {
  if (allow_empty && text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    return nlohmann::json::object();
  }
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {
    // e.what() reads "[json.exception.parse_error.101] parse error at line 1, column 3: ..."
    // (or out_of_range.406 for a number too large for a double).
    std::string message = e.what();
    const auto at = message.find("] ");
    if (at != std::string::npos) message = message.substr(at + 2);
    throw ApiError(400, "malformed JSON", message);
  }
}

std::string type_name(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return "a boolean";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::object: return "an object";
    case nlohmann::json::value_t::number_float: return "a number";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned: return "an integer";
    default: return "binary data";
  }
}

Fields::Fields(const nlohmann::json& value, std::string path) : value_(value), path_(std::move(path)) {
  if (!value_.is_object()) {
    throw invalid_field(path_.empty() ? "body" : path_, "expected an object, got " + type_name(value_));
  }
}

std::string Fields::path_of(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

const nlohmann::json* Fields::any(const std::string& key) {
  known_.insert(key);
  auto it = value_.find(key);
  return it == value_.end() ? nullptr : &*it;
}

std::optional<std::string> Fields::string(const std::string& key, std::size_t min_length,
                                          std::size_t max_length) {
  const nlohmann::json* v = any(key);
  if (!v) return std::nullopt;
  if (!v->is_string()) throw invalid_field(path_of(key), "expected a string, got " + type_name(*v));
  const std::string& s = v->get_ref<const std::string&>();
  if (s.size() < min_length || s.size() > max_length) {
    throw invalid_field(path_of(key), "must be " + std::to_string(min_length) + " to " +
                                          std::to_string(max_length) + " characters long, got " +
                                          std::to_string(s.size()));
  }
  return s;
}

std::optional<bool> Fields::boolean(const std::string& key) {
  const nlohmann::json* v = any(key);
  if (!v) return std::nullopt;
  if (!v->is_boolean()) throw invalid_field(path_of(key), "expected true or false, got " + type_name(*v));
  return v->get<bool>();
}

std::optional<std::int64_t> Fields::integer(const std::string& key, std::int64_t min, std::int64_t max) {
  const nlohmann::json* v = any(key);
  if (!v) return std::nullopt;
  if (!v->is_number_integer()) throw invalid_field(path_of(key), "expected an integer, got " + type_name(*v));
  if (v->is_number_unsigned() && v->get<std::uint64_t>() > static_cast<std::uint64_t>(max)) {
    throw invalid_field(path_of(key), "must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                                          "], got " + v->dump());
  }
  const std::int64_t n = v->get<std::int64_t>();
  if (n < min || n > max) {
    throw invalid_field(path_of(key), "must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                                          "], got " + std::to_string(n));
  }
  return n;
}

std::optional<std::vector<std::string>> Fields::strings(const std::string& key, std::size_t max_items,
                                                        std::size_t min_length, std::size_t max_length) {
  const nlohmann::json* v = any(key);
  if (!v) return std::nullopt;
  if (!v->is_array()) throw invalid_field(path_of(key), "expected an array of strings, got " + type_name(*v));
  if (v->size() > max_items) {
    throw invalid_field(path_of(key), "at most " + std::to_string(max_items) + " items, got " +
                                          std::to_string(v->size()));
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v->size(); ++i) {
    const nlohmann::json& item = (*v)[i];
    const std::string at = path_of(key) + "[" + std::to_string(i) + "]";
    if (!item.is_string()) throw invalid_field(at, "expected a string, got " + type_name(item));
    const std::string& s = item.get_ref<const std::string&>();
    if (s.size() < min_length || s.size() > max_length) {
      throw invalid_field(at, "must be " + std::to_string(min_length) + " to " + std::to_string(max_length) +
                                  " characters long, got " + std::to_string(s.size()));
    }
    out.push_back(s);
  }
  return out;
}

const nlohmann::json* Fields::object(const std::string& key) {
  const nlohmann::json* v = any(key);
  if (v && !v->is_object()) throw invalid_field(path_of(key), "expected an object, got " + type_name(*v));
  return v;
}

std::optional<std::string> Fields::choice(const std::string& key, const std::vector<std::string>& choices) {
  std::optional<std::string> s = string(key);
  if (s && std::find(choices.begin(), choices.end(), *s) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    throw invalid_field(path_of(key), "must be one of " + list + ", got \"" + *s + "\"");
  }
  return s;
}

void Fields::finish() const {
  for (const auto& [key, value] : value_.items()) {
    if (!known_.count(key)) {
      std::string list;
      for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
      throw invalid_field(path_of(key), "unknown field (expected " + (list.empty() ? "none" : list) + ")");
    }
  }
}

std::optional<std::string> percent_decode(std::string_view text, bool plus_is_space) {
  std::string out;
  out.reserve(text.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = hex(text[i + 1]), lo = hex(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (c == '+' && plus_is_space) {
      c = ' ';
    }
    if (c == '\0') return std::nullopt;
    out.push_back(c);
  }
  return out;
}

std::map<std::string, std::string> parse_query(std::string_view query) {
  std::map<std::string, std::string> out;
  std::size_t start = 0;
  while (start <= query.size()) {
    std::size_t end = query.find('&', start);
    if (end == std::string_view::npos) end = query.size();
    const std::string_view pair = query.substr(start, end - start);
    if (!pair.empty()) {
      const std::size_t eq = pair.find('=');
      const auto key = percent_decode(pair.substr(0, eq), true);
      const auto value = percent_decode(eq == std::string_view::npos ? "" : pair.substr(eq + 1), true);
      if (!key || !value) throw ApiError(400, "malformed query", "bad percent escape in \"" + std::string(pair) + "\"");
      out[*key] = *value;
    }
    start = end + 1;
  }
  return out;
}

std::optional<std::int64_t> query_integer(const std::map<std::string, std::string>& query,
                                          const std::string& key, std::int64_t min, std::int64_t max) {
  auto it = query.find(key);
  if (it == query.end()) return std::nullopt;
  const std::string& text = it->second;
  std::size_t used = 0;
  long long value = 0;
  try {
    value = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size()) {
    throw invalid_field(key, "expected an integer, got \"" + text + "\"");
  }
  if (value < min || value > max) {
    throw invalid_field(key, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " + text);
  }
  return value;
}

}  // namespace affmap::server::api
