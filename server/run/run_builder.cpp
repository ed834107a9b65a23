#include "server/run/run_builder.h"

#include <filesystem>
#include <fstream>

#include "engine/core/error.h"
#include "engine/explore/effect_detectors.h"
#include "engine/explore/perception_pipeline.h"
#include "server/version.h"

namespace affmap::server {
namespace {

nlohmann::json read_json(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw Error(what + ": cannot open " + path);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(what + ": " + path + " is not valid JSON: " + e.what());
  }
}

}  // namespace

std::vector<engine::explore::Requirement> load_requirements(
    const engine::explore::ExperimentConfig& config, const std::string& base_dir) {
  std::vector<engine::explore::Requirement> out;
  for (const std::string& name : config.affordance.requires_) {
    const std::string what = "requirements." + name;
    if (!config.requirements.contains(name)) {
      throw Error("affordance " + config.affordance.name + " requires " + name +
                  ": give its model with --require " + name + "=FILE (a model state or a run.json) "
                  "or in the config's requirements." + name + ".model");
    }
    const nlohmann::json& source = config.requirements.at(name);
    if (!source.is_object() || !source.contains("model") || !source["model"].is_string()) {
      throw Error(what + " must be {\"model\": \"path to a model or run.json\"}");
    }
    std::filesystem::path path = source["model"].get<std::string>();
    if (path.is_relative() && !base_dir.empty()) path = std::filesystem::path(base_dir) / path;
    nlohmann::json json = read_json(path.string(), what);
    if (json.contains("model") && json["model"].is_object()) json = json["model"];  // a run.json
    try {
      out.push_back({name, engine::cmm::Model::from_json(json)});
    } catch (const Error& e) {
      throw Error(what + ": " + path.string() + ": " + e.what());
    }
  }
  return out;
}

BuiltRun build_run(const engine::explore::ExperimentConfig& config, const RobotChoice& robot,
                   std::vector<engine::explore::Requirement> requirements) {
  using namespace engine::explore;
  BuiltRobot built = build_robot(robot, config.robot, config.affordance.name, config.seed_for("robot"));
  auto explorer = std::make_unique<Explorer>(
      config.affordance, config.exploration, config.classifier, engine::perception::kFeatureDimension,
      make_describer(config.perception),
      make_detector(config.affordance.detector, config.detectors, config.perception.workspace),
      std::move(requirements), config.seed_for("explorer"));
  BuiltRun out;
  out.description = {{"robot", built.description},
                     {"seeds",
                      {{"run", config.seed},
                       {"explorer", config.seed_for("explorer")},
                       {"classifier", config.classifier.seed},
                       {"robot", config.seed_for("robot")}}}};
  if (!built.held_out.empty()) {
    const SceneDescriber describe = make_describer(config.perception);
    for (BuiltRobot::HeldOut& h : built.held_out) {
      core::Observation observation;
      observation.cloud = std::move(h.cloud);
      observation.cloud.labels.clear();
      Scene scene = describe(std::move(observation));
      std::vector<bool> truth = segment_truth(scene.segmentation, h.truth);
      out.held_out.push_back({h.name, std::move(scene), std::move(truth)});
    }
  }
  RunLimits limits;
  limits.metrics_every = config.metrics_every;
  limits.last_iteration = config.iterations;
  out.run = std::make_unique<Run>(std::move(built.robot), std::move(explorer), std::move(built.truth), limits);
  if (built.objects) out.run->set_object_source(std::move(built.objects));
  if (built.target_truth) out.run->set_target_truth(std::move(built.target_truth));
  return out;
}

nlohmann::json stored_run_config(const engine::explore::ExperimentConfig& config,
                                 const RobotChoice& robot,
                                 const std::vector<engine::explore::Requirement>& requirements) {
  nlohmann::json models = nlohmann::json::object();
  for (const auto& r : requirements) models[r.name] = r.model.to_json();
  return {{"experiment", engine::explore::to_json(config)},
          {"robot", to_string(robot)},
          {"required_models", models}};
}

StoredRunConfig parse_stored_run_config(const nlohmann::json& stored, std::int64_t id) {
  const std::string run = "run " + std::to_string(id);
  if (!stored.is_object() || !stored.contains("experiment") || !stored.contains("robot") ||
      !stored["robot"].is_string()) {
    throw Error(run + " has no experiment config (it was not recorded by affmap run or serve)");
  }
  StoredRunConfig out;
  try {
    out.config = engine::explore::experiment_from_json(stored["experiment"]);
    out.robot = parse_robot_choice(stored["robot"].get<std::string>());
    if (stored.contains("required_models")) {
      for (const auto& [name, model] : stored["required_models"].items()) {
        out.requirements.push_back({name, engine::cmm::Model::from_json(model)});
      }
    }
  } catch (const Error& e) {
    throw Error(run + ": its stored config does not rebuild: " + e.what());
  }
  return out;
}

nlohmann::json run_record(const engine::explore::ExperimentConfig& config,
                          const nlohmann::json& description, const std::string& status,
                          const std::string& error, const Run& run) {
  nlohmann::json record = {{"format", "affmap.run"},
                           {"version", 1},
                           {"program", std::string("affmap ") + kVersion + " (" + kRevision + ")"},
                           {"status", status},
                           {"iterations", run.explorer().iteration()},
                           {"config", engine::explore::to_json(config)},
                           {"built", description},
                           {"model", run.explorer().model().to_json()}};
  if (!error.empty()) record["error"] = error;
  return record;
}

}  // namespace affmap::server
