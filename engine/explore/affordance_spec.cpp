#include "engine/explore/affordance_spec.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/perception/affordances_map.h"

namespace affmap::engine::explore {
namespace {

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 32) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

std::string string_field(const nlohmann::json& value, const std::string& key) {
  if (!value.is_string()) throw Error("affordance." + key + " must be a string");
  return value.get<std::string>();
}

DetectorKind parse_detector(const std::string& text) {
  if (text == "change") return DetectorKind::change;
  if (text == "screen") return DetectorKind::screen;
  if (text == "gripper") return DetectorKind::gripper;
  if (text == "operator") return DetectorKind::operator_;
  throw Error("affordance.detector must be \"change\", \"screen\", \"gripper\" or \"operator\", got \"" +
              text + "\"");
}

BootstrapRule parse_bootstrap(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("affordance.bootstrap must be an object");
  BootstrapRule rule;
  for (const auto& [key, value] : json.items()) {
    if (key == "min_per_class") {
      if (!value.is_number_integer()) {
        throw Error("affordance.bootstrap.min_per_class must be an integer");
      }
      const auto n = value.get<long long>();
      if (n < 0 || n > 1000) {
        throw Error("affordance.bootstrap.min_per_class must be in [0, 1000], got " +
                    std::to_string(n));
      }
      rule.min_per_class = static_cast<int>(n);
    } else if (key == "choice") {
      const std::string text = value.is_string() ? value.get<std::string>() : "";
      if (text == "uniform") {
        rule.choice = BootstrapChoice::uniform;
      } else if (text == "required") {
        rule.choice = BootstrapChoice::required;
      } else {
        throw Error("affordance.bootstrap.choice must be \"uniform\" or \"required\"");
      }
    } else if (key == "max_interactions") {
      if (!value.is_number_integer()) throw Error("affordance.bootstrap.max_interactions must be an integer");
      const auto n = value.get<long long>();
      if (n < 0 || n > 100000) {
        throw Error("affordance.bootstrap.max_interactions must be in [0, 100000], got " + std::to_string(n));
      }
      rule.max_interactions = static_cast<int>(n);
    } else {
      throw Error("unknown key affordance.bootstrap." + key +
                  " (expected min_per_class, choice, max_interactions)");
    }
  }
  return rule;
}

}  // namespace

std::string_view to_string(DetectorKind kind) {
  switch (kind) {
    case DetectorKind::change: return "change";
    case DetectorKind::screen: return "screen";
    case DetectorKind::gripper: return "gripper";
    case DetectorKind::operator_: return "operator";
  }
  return "change";
}

std::string_view to_string(BootstrapChoice choice) {
  return choice == BootstrapChoice::uniform ? "uniform" : "required";
}

void AffordanceSpec::validate() const {
  if (!valid_name(name)) {
    throw Error("affordance.name must be 1-32 characters among a-z, 0-9, '_' and '-', got \"" +
                name + "\"");
  }
  for (const std::string& r : requires_) {
    if (!valid_name(r)) throw Error("affordance.requires has an invalid name \"" + r + "\"");
    if (r == name) throw Error("affordance " + name + " cannot require itself");
  }
  if (bootstrap.min_per_class < 0 || bootstrap.min_per_class > 1000) {
    throw Error("affordance.bootstrap.min_per_class must be in [0, 1000], got " +
                std::to_string(bootstrap.min_per_class));
  }
  if (bootstrap.choice == BootstrapChoice::required && requires_.empty()) {
    throw Error("affordance.bootstrap.choice \"required\" needs affordance.requires");
  }
}

nlohmann::json to_json(const AffordanceSpec& spec) {
  return {{"name", spec.name},
          {"primitive", core::to_string(spec.primitive)},
          {"detector", to_string(spec.detector)},
          {"requires", spec.requires_},
          {"colour", perception::to_string(spec.colour)},
          {"bootstrap",
           {{"min_per_class", spec.bootstrap.min_per_class},
            {"choice", to_string(spec.bootstrap.choice)},
            {"max_interactions", spec.bootstrap.max_interactions}}}};
}

AffordanceSpec affordance_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("affordance must be an object");
  if (!json.contains("name")) throw Error("affordance.name is missing");
  AffordanceSpec spec;
  for (const auto& [key, value] : json.items()) {
    if (key == "name") {
      spec.name = string_field(value, key);
    } else if (key == "primitive") {
      try {
        spec.primitive = core::parse_primitive(string_field(value, key));
      } catch (const Error& e) {
        throw Error(std::string("affordance.") + e.what());
      }
    } else if (key == "detector") {
      spec.detector = parse_detector(string_field(value, key));
    } else if (key == "requires") {
      if (!value.is_array()) throw Error("affordance.requires must be an array of names");
      for (const auto& r : value) spec.requires_.push_back(string_field(r, "requires[]"));
    } else if (key == "colour") {
      try {
        spec.colour = perception::parse_colour(string_field(value, key));
      } catch (const Error& e) {
        throw Error(std::string("affordance.") + e.what());
      }
    } else if (key == "bootstrap") {
      spec.bootstrap = parse_bootstrap(value);
    } else {
      throw Error("unknown key affordance." + key +
                  " (expected name, primitive, detector, requires, colour, bootstrap)");
    }
  }
  spec.validate();
  return spec;
}

}  // namespace affmap::engine::explore
