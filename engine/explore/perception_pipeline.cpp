#include "engine/explore/perception_pipeline.h"

#include <utility>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace affmap::engine::explore {
namespace {

template <typename Parse>
auto section(const nlohmann::json& value, const std::string& key, Parse&& parse) {
  try {
    return parse(value);
  } catch (const Error& e) {
    throw Error("perception." + key + ": " + e.what());
  }
}

}  // namespace

void PerceptionOptions::validate() const {
  workspace.validate();
  supervoxels.validate();
  features.validate();
}

nlohmann::json to_json(const PerceptionOptions& options) {
  return {{"workspace", perception::to_json(options.workspace)},
          {"supervoxels", perception::to_json(options.supervoxels)},
          {"features", perception::to_json(options.features)}};
}

PerceptionOptions perception_from_json(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("perception must be an object");
  PerceptionOptions options;
  bool radius_given = false;
  for (const auto& [key, value] : json.items()) {
    if (key == "workspace") {
      options.workspace = section(value, key, perception::workspace_from_json);
    } else if (key == "supervoxels") {
      options.supervoxels = section(value, key, perception::supervoxel_options_from_json);
    } else if (key == "features") {
      options.features = section(value, key, perception::feature_options_from_json);
      radius_given = value.is_object() && value.contains("fpfh_radius");
    } else {
      throw Error("unknown key perception." + key + " (expected workspace, supervoxels, features)");
    }
  }
  if (!radius_given) options.features.fpfh_radius = options.supervoxels.seed_resolution;
  options.validate();
  return options;
}

SceneDescriber make_describer(const PerceptionOptions& options) {
  options.validate();
  return [options](core::Observation observation) {
    Scene scene;
    observation.cloud = perception::crop(observation.cloud, options.workspace);
    scene.segmentation = perception::segment(observation.cloud, options.supervoxels);
    scene.features = perception::describe(observation.cloud, scene.segmentation, options.features);
    scene.observation = std::move(observation);
    return scene;
  };
}

}  // namespace affmap::engine::explore
