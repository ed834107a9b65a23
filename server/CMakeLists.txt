find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/server/version.h @ONLY)

affmap_library(affmap_server
  SOURCES
    cli/cmm_command.cpp
    cli/csv.cpp
    cli/runs_command.cpp
    run/progress.cpp
    cli/run_command.cpp
    cli/experiment_command.cpp
    cli/sim_command.cpp
    run/robot_factory.cpp
    cli/perception_commands.cpp
    run/run.cpp
    run/csv_outputs.cpp
    run/run_builder.cpp
    run/open_run.cpp
    run/run_export.cpp
    run/run_files.cpp
    run/headless.cpp
    run/holdout_evaluation.cpp
    run/store_listener.cpp
    run/affordances_figure.cpp
    run/replication_figures.cpp
    run/pooled_results.cpp
    run/scene_set.cpp
    run/scene_experiment.cpp
    cli/serve_command.cpp
    cli/bag_command.cpp
    api/json_input.cpp
    api/ws_messages.cpp
    api/api.cpp
    api/run_requests.cpp
    live/records_json.cpp
    live/map_frame.cpp
    live/run_manager.cpp
    live/rviz_maps.cpp
    net/static_files.cpp
    net/access.cpp
    net/http_server.cpp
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
    CLI11::CLI11
    spdlog::spdlog
    nlohmann_json::nlohmann_json
    opencv_imgproc
    opencv_imgcodecs
    Boost::headers
    Threads::Threads)
target_include_directories(affmap_server PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(affmap_server PRIVATE AFFMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(affmap main.cpp)
target_link_libraries(affmap PRIVATE affmap_server affmap_warnings)
set_target_properties(affmap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
