#include "engine/core/options_json.h"

#include <charconv>
#include <cmath>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace affmap::core {
namespace {

/// The fewest digits that read back as `v`, written plainly (100000, 0.01)
/// between 1e-4 and 1e15 and in scientific notation (1e-06) beyond.
template <typename T>
std::string shortest(T v) {
  char buffer[400];
  const T magnitude = std::abs(v);
  const std::chars_format format = v == 0 || (magnitude >= T(1e-4) && magnitude < T(1e15))
                                       ? std::chars_format::fixed
                                       : std::chars_format::scientific;
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v, format);
  if (ec != std::errc()) return std::to_string(v);
  return std::string(buffer, end);
}

}  // namespace

std::string show(double v) {
  const auto f = static_cast<float>(v);
  if (std::isfinite(v) && static_cast<double>(f) == v) return shortest(f);
  return shortest(v);
}
std::string show(float v) { return shortest(v); }
std::string exact_text(double v) { return shortest(v); }
std::string exact_text(float v) { return shortest(v); }

double as_written(float v) {
  if (!std::isfinite(v)) return static_cast<double>(v);
  const std::string text = shortest(v);
  return std::strtod(text.c_str(), nullptr);
}

void check_range(const std::string& kind, const std::string& key, double value, double lo, double hi,
                 LowerBound lower) {
  const bool open = lower == LowerBound::open;
  if (!((open ? value > lo : value >= lo) && value <= hi)) {
    throw Error(kind + " option " + key + " must be in " + (open ? "(" : "[") + show(lo) + ", " + show(hi) +
                "], got " + show(value));
  }
}

void read_options(const nlohmann::json& json, const std::string& kind, const std::vector<OptionField>& fields,
                  const OtherKey& other, const std::string& prefix, const std::string& expected) {
  if (!json.is_object()) {
    throw Error(prefix.empty() ? kind + " options must be a JSON object"
                               : kind + " option " + prefix.substr(0, prefix.size() - 1) + " must be a JSON object");
  }
  for (const auto& [key, value] : json.items()) {
    const std::string name = prefix + key;
    const OptionField* field = nullptr;
    for (const OptionField& f : fields) {
      if (f.key == key) field = &f;
    }
    if (!field) {
      if (other && other(key, value)) continue;
      std::string list = expected;
      if (list.empty()) {
        for (const OptionField& f : fields) list += (list.empty() ? "" : ", ") + f.key;
      }
      throw Error("unknown " + kind + " option \"" + name + "\" (expected " + list + ")");
    }
    const auto fail = [&](const char* what) { throw Error(kind + " option " + name + " must be " + what); };
    if (auto* f = std::get_if<float*>(&field->target)) {
      if (!value.is_number()) fail("a number");
      **f = value.get<float>();
    } else if (auto* d = std::get_if<double*>(&field->target)) {
      if (!value.is_number()) fail("a number");
      **d = value.get<double>();
    } else if (auto* i = std::get_if<OptionField::Integer>(&field->target)) {
      if (!value.is_number_integer()) fail("an integer");
      const auto v = value.get<long long>();
      if (v < i->lo || v > i->hi) {
        throw Error(kind + " option " + name + " must be in [" + std::to_string(i->lo) + ", " +
                    std::to_string(i->hi) + "], got " + std::to_string(v));
      }
      *i->target = static_cast<int>(v);
    } else if (auto* u = std::get_if<std::uint64_t*>(&field->target)) {
      if (!value.is_number_unsigned()) fail("a non-negative integer");
      **u = value.get<std::uint64_t>();
    } else if (auto* b = std::get_if<bool*>(&field->target)) {
      if (!value.is_boolean()) fail("true or false");
      **b = value.get<bool>();
    } else if (auto* s = std::get_if<std::string*>(&field->target)) {
      if (!value.is_string()) fail("a string");
      **s = value.get<std::string>();
    } else if (auto* n = std::get_if<OptionField::Named>(&field->target)) {
      if (!value.is_string()) fail("a string");
      n->set(value.get<std::string>());
    }
  }
}

}  // namespace affmap::core
