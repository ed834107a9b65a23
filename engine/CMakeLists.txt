# engine/: the method, pure. It links Eigen, Boost.Math (and later PCL and
# OpenCV) only; nothing from robot/, db/ or server/.
add_subdirectory(core)
add_subdirectory(cmm)
add_subdirectory(perception)
add_subdirectory(explore)
