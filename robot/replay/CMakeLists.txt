affmap_library(affmap_robot_replay FOLDER robot/replay
  SOURCES replay_robot.cpp
  LINKS affmap_robot affmap_engine_core Eigen3::Eigen)
