affmap_test(affmap_robot_sim_test
  SOURCES
    shape_test.cpp
    scene_json_test.cpp
    options_test.cpp
    virtual_kinect_test.cpp
    physics_test.cpp
    sim_robot_test.cpp
    sim_state_test.cpp
    rollout_truth_test.cpp
    scene_generator_test.cpp
  LINKS affmap_robot_sim nlohmann_json::nlohmann_json LABELS robot)

# The engine's effect detectors on simulator observations.
affmap_test(affmap_robot_sim_detector_test
  SOURCES detector_agreement_test.cpp screen_locator_test.cpp detector_scenes_test.cpp supervoxel_methods_test.cpp
  LINKS affmap_robot_sim affmap_engine_perception affmap_engine_explore LABELS robot)
