# robot/ros against a real master: each test binary starts rosmaster on a free
# port (ros_test_env.h) and stops it. Label: ros.
affmap_test(affmap_robot_ros_unit_test
  SOURCES message_conversion_test.cpp ros_options_test.cpp
  LINKS affmap_robot_ros LABELS ros)

affmap_test(affmap_robot_ros_test
  SOURCES ros_robot_test.cpp
  LINKS affmap_robot_ros affmap_robot_sim LABELS ros)
add_dependencies(affmap_robot_ros_test sim_pr2_node)
target_compile_definitions(affmap_robot_ros_test PRIVATE AFFMAP_SIM_PR2_NODE="$<TARGET_FILE:sim_pr2_node>")

# The whole chain: rosmaster + sim_pr2_node + `affmap run --robot ros`.
add_test(NAME affmap_run_over_ros
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_over_ros_test.py
          $<TARGET_FILE:affmap> $<TARGET_FILE:sim_pr2_node> ${PROJECT_SOURCE_DIR})
set_tests_properties(affmap_run_over_ros PROPERTIES LABELS ros TIMEOUT 300)
add_test(NAME affmap_run_over_ros_with_truth
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_over_ros_test.py
          $<TARGET_FILE:affmap> $<TARGET_FILE:sim_pr2_node> ${PROJECT_SOURCE_DIR} truth)
set_tests_properties(affmap_run_over_ros_with_truth PROPERTIES LABELS ros TIMEOUT 300)

# The messages through rosbag and back (no master needed).
affmap_test(affmap_robot_ros_bag_test
  SOURCES bag_round_trip_test.cpp
  LINKS affmap_robot_ros affmap_ros_bag_deps LABELS ros)

# scripts/bench-ros: publication-to-segmentation latency (not a test).
add_executable(affmap_ros_latency_bench ros_latency_bench.cpp)
target_link_libraries(affmap_ros_latency_bench PRIVATE affmap_robot_ros affmap_warnings)

# A recorded session (affmap bag record) replayed offline (--robot bag:FILE).
add_test(NAME affmap_bag_replay
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bag_replay_test.py
          $<TARGET_FILE:affmap> $<TARGET_FILE:sim_pr2_node> ${PROJECT_SOURCE_DIR})
set_tests_properties(affmap_bag_replay PROPERTIES LABELS ros TIMEOUT 300)

# `affmap serve --robot ros`: a served run over ROS, paused by a silent camera, resumed.
add_test(NAME affmap_serve_over_ros
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/serve_over_ros_test.py
          $<TARGET_FILE:affmap> $<TARGET_FILE:sim_pr2_node> ${PROJECT_SOURCE_DIR})
set_tests_properties(affmap_serve_over_ros PROPERTIES LABELS "ros;api" TIMEOUT 400 SKIP_RETURN_CODE 77)
