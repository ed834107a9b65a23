affmap_library(affmap_engine_core
  SOURCES error.cpp label.cpp feature.cpp cloud.cpp action.cpp rng.cpp
  LINKS Eigen3::Eigen)
