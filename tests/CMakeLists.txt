include(GoogleTest)
# Tests and benchmarks may include anything of the project (their own
# helpers under tests/, and the internals they test): the arrows bind the
# product's targets, not its tests.
include_directories(${PROJECT_SOURCE_DIR})
add_subdirectory(engine)
add_subdirectory(db)
add_subdirectory(robot/replay)
add_subdirectory(robot)
add_subdirectory(server)
add_subdirectory(web)
add_subdirectory(include_path)
if(AFFMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The docs lost nothing of the README they were moved from, and their links hold.
find_package(Python3 COMPONENTS Interpreter)
add_test(NAME affmap_docs_check COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-docs)
set_tests_properties(affmap_docs_check PROPERTIES LABELS "docs" TIMEOUT 60 SKIP_RETURN_CODE 77)
