affmap_library(affmap_engine_core FOLDER engine/core
  SOURCES error.cpp label.cpp feature.cpp cloud.cpp action.cpp rng.cpp options_json.cpp
  LINKS Eigen3::Eigen nlohmann_json::nlohmann_json)
