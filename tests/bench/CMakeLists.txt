find_package(benchmark REQUIRED)

add_executable(affmap_cmm_bench cmm_bench.cpp)
target_link_libraries(affmap_cmm_bench PRIVATE affmap_engine_cmm benchmark::benchmark affmap_warnings)

add_executable(affmap_sim_bench sim_bench.cpp)
target_link_libraries(affmap_sim_bench PRIVATE affmap_robot_sim benchmark::benchmark affmap_warnings)
target_compile_definitions(affmap_sim_bench PRIVATE AFFMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(affmap_perception_bench perception_bench.cpp)
target_link_libraries(affmap_perception_bench PRIVATE affmap_engine_perception affmap_engine_cmm affmap_warnings)
target_compile_definitions(affmap_perception_bench PRIVATE AFFMAP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data/real")

# WebSocket load client of scripts/bench-server.
add_executable(affmap_ws_load ws_load_client.cpp)
target_link_libraries(affmap_ws_load PRIVATE Boost::headers nlohmann_json::nlohmann_json Threads::Threads affmap_warnings)

# The CMM's covariance estimators compared on synthetic and real streams
# (scripts/bench cmm-estimators).
add_executable(affmap_cmm_estimators_bench cmm_estimators_bench.cpp)
target_link_libraries(affmap_cmm_estimators_bench PRIVATE affmap_engine_perception affmap_engine_cmm affmap_warnings)
target_compile_definitions(affmap_cmm_estimators_bench PRIVATE AFFMAP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data/real")
