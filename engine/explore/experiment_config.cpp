#include "engine/explore/experiment_config.h"

#include <fstream>
#include <sstream>

#include "engine/core/error.h"

namespace affmap::engine::explore {
namespace {

template <typename Parse>
auto section(const nlohmann::json& value, const std::string& key, Parse&& parse) {
  try {
    return parse(value);
  } catch (const Error& e) {
    const std::string message = e.what();
    // Messages of the sections that already start with their key path
    // ("affordance.name ...") stay; others get it ("exploration: exploration
    // option min_points ...": the key, then the options' own message).
    const bool named = message.rfind(key, 0) == 0 && message.rfind(key + " option", 0) != 0;
    if (named || message.rfind("unknown key " + key, 0) == 0) throw;
    throw Error(key + ": " + message);
  }
}

cmm::Options classifier_from_json(const nlohmann::json& json) {
  if (json.is_object() && json.contains("seed")) {
    throw Error("classifier.seed is not set here: the run's \"seed\" seeds every generator");
  }
  return cmm::options_from_json(json);
}

// SplitMix64 of the seed mixed with the component's name (FNV-1a).
std::uint64_t mix(std::uint64_t seed, const std::string& name) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : name) h = (h ^ c) * 1099511628211ULL;
  std::uint64_t z = seed + h + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

std::uint64_t ExperimentConfig::seed_for(const std::string& component) const {
  return mix(seed, component);
}

void ExperimentConfig::validate() const {
  affordance.validate();
  classifier.validate();
  exploration.validate();
  perception.validate();
  if (iterations < 1 || iterations > 100000) {
    throw Error("iterations must be in [1, 100000], got " + std::to_string(iterations));
  }
  if (metrics_every < 1 || metrics_every > 100000) {
    throw Error("metrics_every must be in [1, 100000], got " + std::to_string(metrics_every));
  }
  if (!robot.is_object()) throw Error("robot must be an object");
  if (!requirements.is_object()) throw Error("requirements must be an object");
  if (affordance.detector == DetectorKind::screen) {
    try {
      detectors.screen.validate();
    } catch (const Error& e) {
      throw Error(std::string("detectors.screen: ") + e.what());
    }
  }
}

nlohmann::json to_json(const ExperimentConfig& c) {
  nlohmann::json classifier = cmm::to_json(c.classifier);
  classifier.erase("seed");
  return {{"name", c.name},
          {"affordance", to_json(c.affordance)},
          {"classifier", classifier},
          {"exploration", to_json(c.exploration)},
          {"perception", to_json(c.perception)},
          {"detectors", to_json(c.detectors)},
          {"iterations", c.iterations},
          {"metrics_every", c.metrics_every},
          {"seed", c.seed},
          {"robot", c.robot},
          {"requirements", c.requirements}};
}

ExperimentConfig experiment_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("an experiment config must be a JSON object");
  if (!json.contains("affordance")) throw Error("affordance is missing");
  ExperimentConfig c;
  for (const auto& [key, value] : json.items()) {
    if (key == "name") {
      if (!value.is_string()) throw Error("name must be a string");
      c.name = value.get<std::string>();
    } else if (key == "affordance") {
      c.affordance = section(value, "affordance", affordance_from_json);
    } else if (key == "classifier") {
      c.classifier = section(value, "classifier", classifier_from_json);
    } else if (key == "exploration") {
      c.exploration = section(value, "exploration", exploration_from_json);
    } else if (key == "perception") {
      c.perception = section(value, "perception", perception_from_json);
    } else if (key == "detectors") {
      c.detectors = section(value, "detectors", detectors_from_json);
    } else if (key == "iterations") {
      if (!value.is_number_integer()) throw Error("iterations must be an integer");
      c.iterations = value.get<std::int64_t>();
    } else if (key == "metrics_every") {
      if (!value.is_number_integer()) throw Error("metrics_every must be an integer");
      c.metrics_every = value.get<std::int64_t>();
    } else if (key == "seed") {
      if (!value.is_number_unsigned() && !(value.is_number_integer() && value.get<long long>() >= 0)) {
        throw Error("seed must be a non-negative integer");
      }
      c.seed = value.get<std::uint64_t>();
    } else if (key == "robot") {
      c.robot = value;
    } else if (key == "requirements") {
      c.requirements = value;
    } else {
      throw Error("unknown key " + key +
                  " (expected name, affordance, classifier, exploration, perception, detectors, "
                  "iterations, metrics_every, seed, robot, requirements)");
    }
  }
  if (c.name.empty()) c.name = c.affordance.name;
  c.classifier.seed = c.seed_for("classifier");
  c.validate();
  return c;
}

ExperimentConfig load_experiment(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the experiment config");
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
  try {
    return experiment_from_json(json);
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
}

}  // namespace affmap::engine::explore
