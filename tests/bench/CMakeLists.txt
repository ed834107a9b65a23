find_package(benchmark REQUIRED)

add_executable(affmap_cmm_bench cmm_bench.cpp)
target_link_libraries(affmap_cmm_bench PRIVATE affmap_engine_cmm benchmark::benchmark affmap_warnings)
