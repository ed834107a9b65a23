#include "db/store_options.h"

#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace affmap::db {
namespace {

void check_range(const char* name, std::int64_t value, std::int64_t low, std::int64_t high,
                 const char* shown) {
  if (value < low || value > high) {
    throw Error(std::string("store option ") + name + " must be in " + shown + ", got " +
                std::to_string(value));
  }
}

std::int64_t integer(const std::string& key, const nlohmann::json& value) {
  if (!value.is_number_integer()) throw Error("store option " + key + " must be an integer");
  return value.get<std::int64_t>();
}

}  // namespace

void StoreOptions::validate() const {
  check_range("busy_timeout_ms", busy_timeout_ms, 0, 600000, "[0, 600000]");
  check_range("snapshot_every", snapshot_every, 1, 100000, "[1, 100000]");
  check_range("compress_above", compress_above, 0, 1000000000, "[0, 1e9]");
  check_range("scene_every", scene_every, 0, 100000, "[0, 100000]");
  check_range("scene_point_stride", scene_point_stride, 1, 1000000, "[1, 1000000]");
  check_range("max_page_count", max_page_count, 0, 2147483647, "[0, 2147483647]");
}

nlohmann::json to_json(const StoreOptions& o) {
  return {{"busy_timeout_ms", o.busy_timeout_ms},   {"snapshot_every", o.snapshot_every},
          {"compress_above", o.compress_above},     {"scene_every", o.scene_every},
          {"scene_point_stride", o.scene_point_stride}, {"max_page_count", o.max_page_count},
          {"mark_interrupted", o.mark_interrupted}};
}

StoreOptions store_options_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("store options must be a JSON object");
  StoreOptions o;
  for (const auto& [key, value] : json.items()) {
    if (to_json(o).count(key) == 0) {
      throw Error("unknown store option \"" + key +
                  "\" (expected busy_timeout_ms, snapshot_every, compress_above, scene_every, "
                  "scene_point_stride, max_page_count, mark_interrupted)");
    }
    if (key == "mark_interrupted") {
      if (!value.is_boolean()) throw Error("store option mark_interrupted must be true or false");
      o.mark_interrupted = value.get<bool>();
      continue;
    }
    const std::int64_t v = integer(key, value);
    // Out-of-int values are caught by validate() through the 64-bit copy.
    auto narrow = [&](int& field, std::int64_t high, const char* shown) {
      check_range(key.c_str(), v, 0, high, shown);
      field = static_cast<int>(v);
    };
    if (key == "busy_timeout_ms") {
      narrow(o.busy_timeout_ms, 600000, "[0, 600000]");
    } else if (key == "snapshot_every") {
      check_range("snapshot_every", v, 1, 100000, "[1, 100000]");
      o.snapshot_every = static_cast<int>(v);
    } else if (key == "compress_above") {
      o.compress_above = v;
    } else if (key == "scene_every") {
      narrow(o.scene_every, 100000, "[0, 100000]");
    } else if (key == "scene_point_stride") {
      check_range("scene_point_stride", v, 1, 1000000, "[1, 1000000]");
      o.scene_point_stride = static_cast<int>(v);
    } else {
      o.max_page_count = v;
    }
  }
  o.validate();
  return o;
}

}  // namespace affmap::db
