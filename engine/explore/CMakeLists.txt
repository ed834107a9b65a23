affmap_library(affmap_engine_explore FOLDER engine/explore
  SOURCES
    affordance_spec.cpp
    choice.cpp
    effect_detectors.cpp
    experiment_config.cpp
    exploration_options.cpp
    explorer.cpp
    metrics.cpp
    perception_pipeline.cpp
    scoring.cpp
  LINKS affmap_engine_perception affmap_engine_cmm affmap_engine_core Eigen3::Eigen nlohmann_json::nlohmann_json)
