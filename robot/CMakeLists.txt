# robot/: the robot port (robot.h) and its adapters, one folder each.
add_library(affmap_robot INTERFACE)
target_include_directories(affmap_robot INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(affmap_robot INTERFACE affmap_engine_core nlohmann_json::nlohmann_json)
add_subdirectory(sim)
add_subdirectory(replay)
add_subdirectory(ros)
