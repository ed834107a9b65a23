# Tests of the SQLite store (db/).
find_package(SQLite3 REQUIRED)

affmap_test(affmap_db_test
  SOURCES
    run_status_test.cpp
    store_options_test.cpp
    codec_test.cpp
    migrations_test.cpp
    store_test.cpp
    store_iteration_test.cpp
    store_resume_test.cpp
    store_faults_test.cpp
    store_concurrency_test.cpp
    store_owner_test.cpp
    store_import_test.cpp
  LINKS affmap_db SQLite::SQLite3 Threads::Threads
  LABELS db)

# The crash test kills this driver with SIGKILL at random moments.
add_executable(store_crash_driver store_crash_driver.cpp)
target_link_libraries(store_crash_driver PRIVATE affmap_db affmap_warnings)
affmap_test(affmap_db_crash_test
  SOURCES store_crash_test.cpp
  LINKS affmap_db SQLite::SQLite3
  LABELS db)
target_compile_definitions(affmap_db_crash_test PRIVATE
  AFFMAP_CRASH_DRIVER="$<TARGET_FILE:store_crash_driver>")
add_dependencies(affmap_db_crash_test store_crash_driver)

# The store's benchmark (scripts/bench-store); its source sits with the
# other benchmarks, the binary in build/tests/bench.
if(AFFMAP_BUILD_BENCH)
  add_executable(affmap_store_bench ${PROJECT_SOURCE_DIR}/tests/bench/store_bench.cpp)
  target_link_libraries(affmap_store_bench PRIVATE affmap_db SQLite::SQLite3 affmap_warnings)
  set_target_properties(affmap_store_bench PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/bench)
endif()

# `affmap runs` on its own (the whole affmap_server is not needed for it).
find_package(CLI11 REQUIRED)
affmap_test(affmap_db_runs_command_test
  SOURCES runs_command_test.cpp ${PROJECT_SOURCE_DIR}/server/cli/runs_command.cpp
          ${PROJECT_SOURCE_DIR}/server/run/run_export.cpp ${PROJECT_SOURCE_DIR}/server/run/sample_rows.cpp
  LINKS affmap_db affmap_engine_core CLI11::CLI11 SQLite::SQLite3
  LABELS db)

# The store with the real Explorer, wired as the run wires it.
affmap_test(affmap_db_explorer_test
  SOURCES store_explorer_test.cpp
  LINKS affmap_db affmap_engine_explore SQLite::SQLite3
  LABELS db)
