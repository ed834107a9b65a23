# robot/: the robot port (robot.h) and its adapters, one folder each.
add_library(affmap_robot INTERFACE)
file(GLOB port_headers RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
affmap_expose(affmap_robot INTERFACE ${port_headers})
target_link_libraries(affmap_robot INTERFACE affmap_engine_core nlohmann_json::nlohmann_json)
add_subdirectory(sim)
add_subdirectory(replay)
add_subdirectory(ros)
