# Helpers shared by every folder's CMakeLists.

# Warnings for our own code only (third-party headers are included as SYSTEM
# through their imported targets).
add_library(affmap_warnings INTERFACE)
target_compile_options(affmap_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>)

# affmap_expose(TARGET SCOPE PATH...): the include path TARGET gives (SCOPE
# PUBLIC or INTERFACE) holds only these folders or files of the source tree,
# linked into a tree of its own in the build folder
# (build/include/TARGET/PATH -> PATH). What a target may include is thus
# what it links, its own folder and those of the targets it links, so an
# include against the arrows of DESIGN.md does not build.
function(affmap_expose target scope)
  set(tree ${PROJECT_BINARY_DIR}/include/${target})
  foreach(path IN LISTS ARGN)
    if(NOT EXISTS ${PROJECT_SOURCE_DIR}/${path})
      message(FATAL_ERROR "affmap_expose(${target}): no ${path} in the source tree")
    endif()
    get_filename_component(parent ${tree}/${path} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    if(IS_SYMLINK ${tree}/${path})
      file(REMOVE ${tree}/${path})
    endif()
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${path} ${tree}/${path} SYMBOLIC)
  endforeach()
  target_include_directories(${target} ${scope} ${tree})
endfunction()

# affmap_library(NAME FOLDER DIR SOURCES... LINKS ...): one library target per
# folder DIR (relative to the project's root), whose headers are all it
# exposes.
function(affmap_library name)
  cmake_parse_arguments(ARG "" "FOLDER" "SOURCES;LINKS" ${ARGN})
  if(NOT ARG_FOLDER)
    message(FATAL_ERROR "affmap_library(${name}): FOLDER is required")
  endif()
  add_library(${name} STATIC ${ARG_SOURCES})
  affmap_expose(${name} PUBLIC ${ARG_FOLDER})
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
