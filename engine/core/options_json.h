#pragma once
/// @file
/// What every options struct needs to read and write its JSON: numbers
/// shown as the user wrote them, range checks with one message format, and
/// a reader that walks an object's keys against a table of fields.
///
/// Messages read "<kind> option <key> must be ...": kind is what the
/// options configure ("change detector", "kinect"), key the field's path
/// inside them ("noise.min_range").

#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace affmap::core {

/// The shortest text that reads back as the same value: show(0.01f) is
/// "0.01", show(0.1) is "0.1", show(1e-6) is "1e-06". A double that holds a
/// float exactly (a float option passed on as a double) is shown as that
/// float: show(double(0.01f)) is "0.01".
std::string show(double v);
std::string show(float v);

/// The shortest text that reads back as exactly this value of this type
/// (lossless, for data files: a double is never shown as a float).
std::string exact_text(double v);
std::string exact_text(float v);

/// A number for JSON as its user wrote it: a float becomes the double of its
/// shortest decimal (0.01f → 0.01, not 0.009999999776482582), which reads
/// back as the same float; other numbers pass unchanged.
double as_written(float v);
inline double as_written(double v) { return v; }
template <typename Integer, std::enable_if_t<std::is_integral_v<Integer>, int> = 0>
Integer as_written(Integer v) {
  return v;
}

/// Whether a range's lower bound is included: [lo, hi] or (lo, hi].
enum class LowerBound { closed, open };

/// @throw affmap::Error "<kind> option <key> must be in [lo, hi], got value"
///        (also for NaN)
void check_range(const std::string& kind, const std::string& key, double value, double lo, double hi,
                 LowerBound lower = LowerBound::closed);

/// One key of an options object and where its value goes: a number (float,
/// double), an integer (int, range-checked as it is read), a non-negative
/// integer (a seed), a boolean, a string, or a name read by a function (an
/// enumeration's value, which throws naming what it takes).
struct OptionField {
  struct Integer {
    int* target;
    long long lo;
    long long hi;
  };
  struct Named {
    std::function<void(const std::string&)> set;
  };
  std::string key;
  std::variant<float*, double*, Integer, std::uint64_t*, bool*, std::string*, Named> target;
};

/// A key the table does not hold: return true when it was read, false when
/// it is unknown.
using OtherKey = std::function<bool(const std::string& key, const nlohmann::json& value)>;

/// Reads `json` key by key into `fields` (keys absent keep their values).
/// @param prefix put before each key in messages ("noise." for a nested object)
/// @param expected the keys to list when one is unknown (empty: the fields')
/// @throw affmap::Error "<kind> options must be a JSON object",
///        "<kind> option KEY must be a number" (an integer, a non-negative
///        integer, true or false, a string), "unknown <kind> option "KEY"
///        (expected a, b, c)", and what a Named field's function throws
void read_options(const nlohmann::json& json, const std::string& kind, const std::vector<OptionField>& fields,
                  const OtherKey& other = {}, const std::string& prefix = "",
                  const std::string& expected = "");

}  // namespace affmap::core
