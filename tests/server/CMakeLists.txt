affmap_test(affmap_server_cli_test
  SOURCES cli/csv_test.cpp cli/cmm_command_test.cpp cli/sim_command_test.cpp
    cli/perception_commands_test.cpp cli/run_command_test.cpp
  LINKS affmap_server LABELS server)
target_compile_definitions(affmap_server_cli_test PRIVATE AFFMAP_BINARY="$<TARGET_FILE:affmap>")
add_dependencies(affmap_server_cli_test affmap)

affmap_test(affmap_server_run_test
  SOURCES run/run_test.cpp run/sample_rows_test.cpp run/detector_sweep_test.cpp
  LINKS affmap_server LABELS server)

affmap_test(affmap_server_headless_test
  SOURCES run/headless_test.cpp
  LINKS affmap_server LABELS server)

affmap_test(affmap_server_sweep_test
  SOURCES run/sweep_test.cpp
  LINKS affmap_server LABELS server)

affmap_test(affmap_server_scene_experiment_test
  SOURCES run/scene_experiment_test.cpp
  LINKS affmap_server LABELS server)

affmap_test(affmap_server_crash_test
  SOURCES run/run_crash_test.cpp
  LINKS affmap_server LABELS server)
target_compile_definitions(affmap_server_crash_test PRIVATE AFFMAP_BINARY="$<TARGET_FILE:affmap>")
add_dependencies(affmap_server_crash_test affmap)

# The HTTP/WebSocket API against a real `affmap serve` on loopback (Python:
# python3-requests, python3-websockets; exit 77 = skipped when missing).
add_test(NAME affmap_server_api_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/api/test_api.py --affmap $<TARGET_FILE:affmap>)
set_tests_properties(affmap_server_api_test PROPERTIES LABELS "server;api" TIMEOUT 600 SKIP_RETURN_CODE 77)

# A short run of the parsers' fuzz target (clang's libFuzzer); scripts/fuzz
# runs it longer. Exit 77 = skipped when clang or its fuzzer runtime is missing.
add_test(NAME affmap_server_fuzz_short COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz --seconds 20
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(affmap_server_fuzz_short PROPERTIES LABELS "server;fuzz" TIMEOUT 600 SKIP_RETURN_CODE 77)

affmap_test(affmap_server_live_test
  SOURCES live/map_frame_test.cpp live/client_paths_test.cpp live/live_map_test.cpp live/run_entry_test.cpp
    live/run_manager_test.cpp live/run_worker_test.cpp live/requirements_test.cpp live/run_registry_test.cpp
  LINKS affmap_server LABELS server)

# The include-arrow check every server folder's build runs: it passes on the
# real server/ folders and rejects a file of run/ that includes live/.
add_test(NAME affmap_server_include_arrows_hold
  COMMAND ${CMAKE_COMMAND} -DFOLDER=live -DMAY_INCLUDE=run -DROOT=${PROJECT_SOURCE_DIR}/server
          -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/arrows_hold.stamp
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckIncludeArrows.cmake)
add_test(NAME affmap_server_include_arrows_reject_a_wrong_one
  COMMAND ${CMAKE_COMMAND} -DFOLDER=run -DMAY_INCLUDE= -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/arrows
          -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/arrows_reject.stamp
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckIncludeArrows.cmake)
set_tests_properties(affmap_server_include_arrows_hold affmap_server_include_arrows_reject_a_wrong_one
  PROPERTIES LABELS server)
set_tests_properties(affmap_server_include_arrows_reject_a_wrong_one PROPERTIES
  PASS_REGULAR_EXPRESSION "arrows/run/wrong_way.h includes server/live/hub.h: server/run may include only server/\\{run\\}")

affmap_test(affmap_server_open_run_test
  SOURCES run/open_run_test.cpp
  LINKS affmap_server_run LABELS server)

affmap_test(affmap_server_api_requests_test
  SOURCES api/run_requests_test.cpp
  LINKS affmap_server_api LABELS server)

# A sweep through a real one-node Slurm (scripts/slurm-local), one task
# cancelled halfway and resumed by the collection, against the same
# experiment run locally. Exit 77 = skipped where Slurm cannot start.
add_test(NAME affmap_server_slurm_sweep_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep/slurm_sweep_test.sh $<TARGET_FILE:affmap> ${PROJECT_SOURCE_DIR})
set_tests_properties(affmap_server_slurm_sweep_test PROPERTIES LABELS "server;slurm" TIMEOUT 1200 SKIP_RETURN_CODE 77)
