# cmake -DFOLDER=live "-DMAY_INCLUDE=run" -DROOT=server -DSTAMP=file -P CheckIncludeArrows.cmake
cmake_policy(SET CMP0057 NEW)
#
# Fails when a file of server/FOLDER includes a header of a server folder
# other than its own and those of MAY_INCLUDE (server/version.h, generated,
# may be included anywhere). Writes STAMP when every include is allowed.
file(GLOB files "${ROOT}/${FOLDER}/*.h" "${ROOT}/${FOLDER}/*.cpp")
set(allowed ${FOLDER} ${MAY_INCLUDE})
set(wrong "")
foreach(path IN LISTS files)
  file(STRINGS "${path}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"server/")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"server/([^\"]*)\".*" "\\1" header "${line}")
    if(header STREQUAL "version.h")
      continue()
    endif()
    string(REGEX REPLACE "/.*" "" folder "${header}")
    if(header STREQUAL folder OR NOT folder IN_LIST allowed)
      file(RELATIVE_PATH shown "${ROOT}/.." "${path}")
      list(JOIN allowed ", " names)
      string(APPEND wrong "\n  ${shown} includes server/${header}: server/${FOLDER} may include only server/{${names}}")
    endif()
  endforeach()
endforeach()
if(wrong)
  message(FATAL_ERROR "include arrows of server/${FOLDER} run the wrong way:${wrong}\n"
                      "(the arrows: net -> api -> live -> run, cli -> live, run; see server/CMakeLists.txt)")
endif()
file(WRITE "${STAMP}" "ok\n")
