# robot/sim: the built-in simulator (scene, MuJoCo physics, virtual Kinect,
# primitives, ground truth). Depends on engine/core, Eigen, nlohmann_json
# and MuJoCo (Debian's libmujoco-dev: the physics core, no OpenGL).
find_package(mujoco 2.2 REQUIRED)
affmap_library(affmap_robot_sim FOLDER robot/sim
  SOURCES
    shape.cpp
    scene_object.cpp
    scene.cpp
    scene_json.cpp
    kinect_options.cpp
    virtual_kinect.cpp
    physics_options.cpp
    arm_model.cpp
    mjcf.cpp
    world.cpp
    internal/placement.cpp
    physics.cpp
    rollout_truth.cpp
    sim_options.cpp
    sim_robot.cpp
    sim_state.cpp
    scene_check.cpp
    scene_generator.cpp
    internal/catalogue.cpp
    internal/fixtures.cpp
    internal/groups.cpp
    internal/held_out_kinds.cpp
    internal/layout.cpp
    internal/palette.cpp
    internal/scene_text.cpp
    internal/thing.cpp
    internal/visibility.cpp
  LINKS affmap_robot affmap_engine_core Eigen3::Eigen nlohmann_json::nlohmann_json mujoco::mujoco)
target_compile_definitions(affmap_robot_sim PRIVATE
  AFFMAP_SCENES_DIR="${PROJECT_SOURCE_DIR}/configs/scenes")
