# The include path of each product target holds only the folders it may use
# (cmake/AffmapTargets.cmake, affmap_expose): each file here includes a
# header its target's arrows forbid (DESIGN.md), compiled with exactly that
# target's include path, and must fail to build for want of the header.
# The control includes what server/run links and must build.
function(affmap_include_path_case name target)
  cmake_parse_arguments(ARG "" "MISSING" "" ${ARGN})
  set(object affmap_include_path_${name})
  add_library(${object} OBJECT EXCLUDE_FROM_ALL ${name}.cpp)
  # Only the target's own include path: not the tests' project root.
  set_target_properties(${object} PROPERTIES
    INCLUDE_DIRECTORIES "$<TARGET_PROPERTY:${target},INTERFACE_INCLUDE_DIRECTORIES>")
  target_link_libraries(${object} PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen)
  add_test(NAME ${object}
    COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target ${object})
  set_tests_properties(${object} PROPERTIES LABELS build TIMEOUT 300 RESOURCE_LOCK affmap_build_tree)
  if(ARG_MISSING)
    string(REPLACE "." "\\." missing ${ARG_MISSING})
    set_tests_properties(${object} PROPERTIES
      PASS_REGULAR_EXPRESSION "${missing}: No such file or directory")
  endif()
endfunction()

affmap_include_path_case(run_includes_live affmap_server_run MISSING server/live/hub.h)
affmap_include_path_case(live_includes_net affmap_server_live MISSING server/net/http_server.h)
affmap_include_path_case(engine_includes_robot affmap_engine_explore MISSING robot/robot.h)
affmap_include_path_case(engine_includes_db affmap_engine_explore MISSING db/store.h)
affmap_include_path_case(robot_includes_db affmap_robot_sim MISSING db/store.h)
affmap_include_path_case(robot_includes_perception affmap_robot_sim MISSING engine/perception/supervoxels.h)
affmap_include_path_case(db_includes_robot affmap_db MISSING robot/robot.h)
affmap_include_path_case(run_includes_what_it_links affmap_server_run)
