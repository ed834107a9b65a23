#include "engine/explore/affordance_spec.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"
#include "engine/perception/affordances_map.h"

namespace affmap::engine::explore {
namespace {

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 32) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

constexpr const char* kKind = "affordance";

DetectorKind parse_detector(const std::string& text) {
  if (text == "change") return DetectorKind::change;
  if (text == "screen") return DetectorKind::screen;
  if (text == "gripper") return DetectorKind::gripper;
  if (text == "operator") return DetectorKind::operator_;
  throw Error("affordance option detector must be \"change\", \"screen\", \"gripper\" or \"operator\", got \"" +
              text + "\"");
}

BootstrapChoice parse_bootstrap_choice(const std::string& text) {
  if (text == "uniform") return BootstrapChoice::uniform;
  if (text == "required") return BootstrapChoice::required;
  throw Error("affordance option bootstrap.choice must be \"uniform\" or \"required\", got \"" + text + "\"");
}

/// A name read by `parse`, whose message names the option: "affordance option " + its own.
template <typename Parse>
core::OptionField::Named named(Parse parse) {
  return {[parse](const std::string& text) {
    try {
      parse(text);
    } catch (const Error& e) {
      const std::string message = e.what();
      if (message.rfind("affordance option ", 0) == 0) throw;
      throw Error("affordance option " + message);
    }
  }};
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
    throw Error("affordance option name must be 1-32 characters among a-z, 0-9, '_' and '-', got \"" +
                name + "\"");
  }
  for (const std::string& r : requires_) {
    if (!valid_name(r)) throw Error("affordance option requires has an invalid name \"" + r + "\"");
    if (r == name) throw Error("affordance " + name + " cannot require itself");
  }
  core::check_range(kKind, "bootstrap.min_per_class", bootstrap.min_per_class, 0, 1000);
  core::check_range(kKind, "bootstrap.max_interactions", bootstrap.max_interactions, 0, 100000);
  if (bootstrap.choice == BootstrapChoice::required && requires_.empty()) {
    throw Error("affordance option bootstrap.choice \"required\" needs requires");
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
  if (json.is_object() && !json.contains("name")) throw Error("affordance option name is missing");
  AffordanceSpec spec;
  BootstrapRule& boot = spec.bootstrap;
  core::read_options(
      json, kKind,
      {{"name", &spec.name},
       {"primitive", named([&spec](const std::string& t) { spec.primitive = core::parse_primitive(t); })},
       {"detector", named([&spec](const std::string& t) { spec.detector = parse_detector(t); })},
       {"colour", named([&spec](const std::string& t) { spec.colour = perception::parse_colour(t); })}},
      [&](const std::string& key, const nlohmann::json& value) {
        if (key == "requires") {
          if (!value.is_array()) throw Error("affordance option requires must be an array of names");
          for (const auto& r : value) {
            if (!r.is_string()) throw Error("affordance option requires must be an array of names");
            spec.requires_.push_back(r.get<std::string>());
          }
          return true;
        }
        if (key != "bootstrap") return false;
        core::read_options(value, kKind,
                           {{"min_per_class", core::OptionField::Integer{&boot.min_per_class, 0, 1000}},
                            {"choice", named([&boot](const std::string& t) { boot.choice = parse_bootstrap_choice(t); })},
                            {"max_interactions", core::OptionField::Integer{&boot.max_interactions, 0, 100000}}},
                           {}, "bootstrap.");
        return true;
      },
      "", "name, primitive, detector, requires, colour, bootstrap");
  spec.validate();
  return spec;
}

}  // namespace affmap::engine::explore
