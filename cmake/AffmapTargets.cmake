# Helpers shared by every folder's CMakeLists.

# Warnings for our own code only (third-party headers are included as SYSTEM
# through their imported targets).
add_library(affmap_warnings INTERFACE)
target_compile_options(affmap_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>)

# affmap_library(NAME SOURCES... LINKS ...): one library target per folder.
function(affmap_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINKS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_LINKS} PRIVATE affmap_warnings)
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# affmap_test(NAME SOURCES... LINKS ... [LABELS ...]): one GoogleTest binary,
# registered with ctest test by test.
function(affmap_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINKS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LINKS} GTest::gtest_main affmap_warnings)
  target_compile_definitions(${name} PRIVATE
    AFFMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AFFMAP_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data/real")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
endfunction()
