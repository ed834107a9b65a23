# robot/sim: the built-in simulator (scene, virtual Kinect, primitives,
# ground truth). Depends on engine/core, Eigen and nlohmann_json only.
affmap_library(affmap_robot_sim
  SOURCES
    shape.cpp
    scene_object.cpp
    scene.cpp
    scene_json.cpp
    kinect_options.cpp
    virtual_kinect.cpp
    physics_options.cpp
    arm_model.cpp
    internal/motion.cpp
    physics.cpp
    push_truth.cpp
    sim_options.cpp
    sim_robot.cpp
    sim_state.cpp
  LINKS affmap_robot affmap_engine_core Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(affmap_robot_sim PRIVATE
  AFFMAP_SCENES_DIR="${PROJECT_SOURCE_DIR}/configs/scenes")
