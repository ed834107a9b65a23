add_subdirectory(core)
add_subdirectory(cmm)
add_subdirectory(perception)
add_subdirectory(explore)
