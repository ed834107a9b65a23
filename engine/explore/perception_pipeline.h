#pragma once
/// @file
/// The perception pipeline the exploration runs on every observation
/// (DESIGN.md steps 2–3): workspace crop, VCCS supervoxels, 48-d features.

#include <nlohmann/json_fwd.hpp>

#include "engine/explore/scene.h"
#include "engine/perception/features.h"
#include "engine/perception/supervoxels.h"
#include "engine/perception/workspace.h"

namespace affmap::engine::explore {

struct PerceptionOptions {
  perception::WorkspaceBox workspace;
  perception::SupervoxelOptions supervoxels;
  perception::FeatureOptions features;

  /// @throw affmap::Error naming the field and value
  void validate() const;
};

/// {"workspace": {...}, "supervoxels": {...}, "features": {...}}
nlohmann::json to_json(const PerceptionOptions& options);
/// Reads the sections present over the defaults. The features' FPFH radius
/// defaults to the supervoxels' seed resolution (DESIGN.md) unless given.
/// @throw affmap::Error on an unknown key or a bad value, naming it ("perception.<key>...")
PerceptionOptions perception_from_json(const nlohmann::json& json);

/// Crop → segment → describe. The scene keeps the cropped cloud, which has
/// the size and order of the observed one (points outside the workspace are
/// missing), so segment point indices also index the observation.
/// @throw affmap::Error on invalid options (at creation) or an unusable cloud
SceneDescriber make_describer(const PerceptionOptions& options);

}  // namespace affmap::engine::explore
