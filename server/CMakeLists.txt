find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/server/version.h @ONLY)

# One target per folder of server/, linked so that the arrows run one way:
#   net ──► api ──► live ──► run ──► robot, db, engine
#   cli ──► live, run
# (net holds `affmap serve`, which assembles the server; cli the other
# commands; main.cpp, the binary, both). A folder's include path holds only
# its own folder and those it links (affmap_expose), and its includes are
# checked when it builds: an include of a folder it may not use fails the
# build, naming the file and the arrow.
function(affmap_server_folder folder)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINKS;MAY_INCLUDE" ${ARGN})
  set(name affmap_server_${folder})
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.h)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/${name}.arrows)
  add_custom_command(
    OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -DFOLDER=${folder} "-DMAY_INCLUDE=${ARG_MAY_INCLUDE}"
            -DROOT=${CMAKE_CURRENT_SOURCE_DIR} -DSTAMP=${stamp}
            -P ${PROJECT_SOURCE_DIR}/cmake/CheckIncludeArrows.cmake
    DEPENDS ${ARG_SOURCES} ${headers} ${PROJECT_SOURCE_DIR}/cmake/CheckIncludeArrows.cmake
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "Checking the include arrows of server/${folder}"
    VERBATIM)
  add_custom_target(${name}_arrows DEPENDS ${stamp})
  affmap_library(${name} FOLDER server/${folder} SOURCES ${ARG_SOURCES} LINKS ${ARG_LINKS})
  add_dependencies(${name} ${name}_arrows)
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_compile_definitions(${name} PRIVATE AFFMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# The run: robot factory, building and opening runs, their listeners and
# files, experiments.
affmap_server_folder(run
  SOURCES
    run/robot_factory.cpp
    run/run.cpp
    run/csv_outputs.cpp
    run/run_builder.cpp
    run/open_run.cpp
    run/run_files.cpp
    run/run_export.cpp
    run/sample_rows.cpp
    run/progress.cpp
    run/headless.cpp
    run/holdout_evaluation.cpp
    run/store_listener.cpp
    run/affordances_figure.cpp
    run/replication_figures.cpp
    run/pooled_results.cpp
    run/scene_set.cpp
    run/scene_experiment.cpp
    run/detector_sweep.cpp
    run/slurm.cpp
    run/sweep.cpp
  LINKS
    affmap_engine_cmm
    affmap_db
    affmap_engine_explore
    affmap_engine_perception
    affmap_robot
    affmap_robot_sim
    affmap_robot_replay
    affmap_robot_ros
    affmap_robot_ros_bag
    spdlog::spdlog
    nlohmann_json::nlohmann_json
    opencv_imgproc
    opencv_imgcodecs
    Threads::Threads)

# The server's live runs: the run manager, the hub's map frames, RViz.
affmap_server_folder(live
  MAY_INCLUDE run
  SOURCES
    live/client_paths.cpp
    live/map_frame.cpp
    live/presets.cpp
    live/records_json.cpp
    live/requirements.cpp
    live/run_entry.cpp
    live/run_manager.cpp
    live/run_registry.cpp
    live/stored_maps.cpp
    live/live_map.cpp
    live/run_worker.cpp
    live/rviz_maps.cpp
  LINKS affmap_server_run)

# The JSON API: requests checked and answered.
affmap_server_folder(api
  MAY_INCLUDE live run
  SOURCES
    api/json_input.cpp
    api/run_requests.cpp
    api/ws_messages.cpp
    api/api.cpp
  LINKS affmap_server_live)

# HTTP and WebSocket (Beast).
affmap_server_folder(net
  MAY_INCLUDE api live run
  SOURCES
    net/static_files.cpp
    net/access.cpp
    net/net_parts.cpp
    net/ws_session.cpp
    net/http_session.cpp
    net/http_server.cpp
    net/serve_command.cpp
  LINKS affmap_server_api Boost::headers CLI11::CLI11)

# The command line.
affmap_server_folder(cli
  MAY_INCLUDE live run
  SOURCES
    cli/cmm_command.cpp
    cli/csv.cpp
    cli/runs_command.cpp
    cli/run_command.cpp
    cli/experiment_command.cpp
    cli/sim_command.cpp
    cli/perception_commands.cpp
    cli/bag_command.cpp
  LINKS affmap_server_live CLI11::CLI11)

# Everything of the server, for the binary and the tests.
add_library(affmap_server INTERFACE)
target_link_libraries(affmap_server INTERFACE affmap_server_cli affmap_server_net)

add_executable(affmap main.cpp)
target_link_libraries(affmap PRIVATE affmap_server affmap_warnings)
set_target_properties(affmap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
