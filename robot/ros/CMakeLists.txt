# robot/ros: the PR2 over ROS1 (roscpp), from Debian's ROS packages (see
# scripts/setup), its primitive action (generated here at build time, no
# catkin) and sim_pr2_node, the simulator served over ROS.
find_package(PkgConfig REQUIRED)
set(affmap_ros_modules roscpp actionlib tf2_ros sensor_msgs geometry_msgs actionlib_msgs rosbag_storage)
foreach(module IN LISTS affmap_ros_modules)
  pkg_check_modules(affmap_ros_${module} QUIET ${module})
  if(NOT affmap_ros_${module}_FOUND AND NOT module STREQUAL "rosbag_storage")
    message(FATAL_ERROR "robot/ros needs the ROS1 package '${module}' (pkg-config ${module}): "
      "install ros-core-dev libactionlib-dev libtf2-ros-dev librosbag-dev python3-genmsg "
      "python3-gencpp (scripts/setup does)")
  endif()
endforeach()
foreach(tool /usr/lib/gencpp/gen_cpp.py /usr/lib/actionlib_msgs/genaction.py
             /usr/share/gencpp/msg.h.template /usr/include/rosbag/bag.h
             /usr/include/pluginlib /usr/include/rcpputils)
  if(NOT EXISTS ${tool})
    message(FATAL_ERROR "robot/ros needs ${tool}: install ros-core-dev libactionlib-dev "
      "librosbag-dev python3-gencpp (scripts/setup does)")
  endif()
endforeach()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import genmsg, gencpp"
                RESULT_VARIABLE affmap_genmsg_missing OUTPUT_QUIET ERROR_QUIET)
if(affmap_genmsg_missing)
  message(FATAL_ERROR "robot/ros generates its messages with genmsg/gencpp, which ${Python3_EXECUTABLE} "
    "cannot import: configure with -DPython3_EXECUTABLE=/usr/bin/python3 -DPYTHON_EXECUTABLE=/usr/bin/python3 "
    "(Debian's python3-genmsg python3-gencpp)")
endif()

# --- affmap_msgs/Primitive: .action -> 7 .msg (genaction) -> C++ headers (gencpp).
set(action_file ${CMAKE_CURRENT_SOURCE_DIR}/action/Primitive.action)
set(msg_dir ${CMAKE_CURRENT_BINARY_DIR}/msg)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(msg_names PrimitiveAction PrimitiveActionGoal PrimitiveActionResult PrimitiveActionFeedback
              PrimitiveGoal PrimitiveResult PrimitiveFeedback)
set(msg_files)
set(msg_headers)
foreach(name IN LISTS msg_names)
  list(APPEND msg_files ${msg_dir}/${name}.msg)
  list(APPEND msg_headers ${gen_dir}/affmap_msgs/${name}.h)
endforeach()
add_custom_command(
  OUTPUT ${msg_files}
  COMMAND ${Python3_EXECUTABLE} /usr/lib/actionlib_msgs/genaction.py ${action_file} -o ${msg_dir}
  DEPENDS ${action_file}
  COMMENT "Generating the messages of affmap_msgs/Primitive.action")
set(gen_commands)
foreach(name IN LISTS msg_names)
  add_custom_command(
    OUTPUT ${gen_dir}/affmap_msgs/${name}.h
    COMMAND ${Python3_EXECUTABLE} /usr/lib/gencpp/gen_cpp.py ${msg_dir}/${name}.msg
            -p affmap_msgs -o ${gen_dir}/affmap_msgs -e /usr/share/gencpp
            -I affmap_msgs:${msg_dir} -I std_msgs:/usr/share/std_msgs/msg
            -I geometry_msgs:/usr/share/geometry_msgs/msg
            -I actionlib_msgs:/usr/share/actionlib_msgs/msg
    DEPENDS ${msg_files}
    COMMENT "Generating affmap_msgs/${name}.h")
endforeach()
add_custom_target(affmap_ros_messages DEPENDS ${msg_headers})
add_library(affmap_ros_msgs INTERFACE)
add_dependencies(affmap_ros_msgs affmap_ros_messages)
target_include_directories(affmap_ros_msgs SYSTEM INTERFACE ${gen_dir}
  ${affmap_ros_roscpp_INCLUDE_DIRS})
target_link_libraries(affmap_ros_msgs INTERFACE roscpp_serialization rostime cpp_common)

# --- the ROS libraries, without pcl_conversions (whose link line is all of VTK).
add_library(affmap_ros_deps INTERFACE)
target_include_directories(affmap_ros_deps SYSTEM INTERFACE
  ${affmap_ros_roscpp_INCLUDE_DIRS} ${affmap_ros_actionlib_INCLUDE_DIRS}
  ${affmap_ros_tf2_ros_INCLUDE_DIRS})
target_link_libraries(affmap_ros_deps INTERFACE
  affmap_ros_msgs actionlib tf2_ros tf2 message_filters roscpp rosconsole
  roscpp_serialization rostime xmlrpcpp cpp_common console_bridge
  boost_system boost_filesystem boost_chrono boost_thread Threads::Threads)

affmap_library(affmap_robot_ros FOLDER robot/ros
  SOURCES
    ros_options.cpp
    message_conversion.cpp
    ros_node.cpp
    ros_robot.cpp
    ros_map_publisher.cpp
  LINKS affmap_robot affmap_engine_core Eigen3::Eigen nlohmann_json::nlohmann_json affmap_ros_deps)
target_compile_definitions(affmap_robot_ros PRIVATE
  AFFMAP_ROS_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs/ros")

# rosbag (its headers pull in Debian's pluginlib / class_loader / rcpputils).
add_library(affmap_ros_bag_deps INTERFACE)
target_include_directories(affmap_ros_bag_deps SYSTEM INTERFACE
  /usr/include/pluginlib /usr/include/class_loader /usr/include/rcpputils
  /usr/include/rcutils /usr/include/ament_index_cpp)
target_link_libraries(affmap_ros_bag_deps INTERFACE rosbag_storage class_loader rcpputils rcutils)

affmap_library(affmap_robot_ros_bag FOLDER robot/ros
  SOURCES bag_recorder.cpp bag_robot.cpp
  LINKS affmap_robot_ros affmap_ros_bag_deps)

add_executable(sim_pr2_node sim_pr2_node.cpp)
target_link_libraries(sim_pr2_node PRIVATE affmap_robot_ros affmap_robot_sim CLI11::CLI11 affmap_warnings)
set_target_properties(sim_pr2_node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
