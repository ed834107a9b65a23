# The dashboard's end-to-end tests: Debian's chromium driven by playwright-core
# (web/node_modules, from scripts/setup) against a real `affmap serve`.
# Skipped (exit 77) with the reason when node, chromium or web/node_modules
# are missing. Screenshots: tests/web/artifacts/ of the build folder.
find_program(AFFMAP_NODE node)
if(AFFMAP_NODE)
  add_test(NAME affmap_web_e2e
    COMMAND ${AFFMAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/e2e.mjs
      --affmap $<TARGET_FILE:affmap>
      --web ${PROJECT_SOURCE_DIR}/web
      --out ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  # Map-frame decoding and colouring, in node alone.
  add_test(NAME affmap_web_frame COMMAND ${AFFMAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/frame_test.mjs)
  # The canvas renderer's projection and depth test, in node alone.
  add_test(NAME affmap_web_splat COMMAND ${AFFMAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/splat_test.mjs)
else()
  foreach(name affmap_web_e2e affmap_web_frame affmap_web_splat)
    add_test(NAME ${name}
      COMMAND sh -c "echo 'skipped: node (Node.js >= 20) is not installed; run scripts/setup'; exit 77")
  endforeach()
endif()
set_tests_properties(affmap_web_e2e PROPERTIES
  LABELS web SKIP_RETURN_CODE 77 TIMEOUT 900 PROCESSORS 2)
set_tests_properties(affmap_web_frame affmap_web_splat PROPERTIES LABELS web SKIP_RETURN_CODE 77 TIMEOUT 60)
