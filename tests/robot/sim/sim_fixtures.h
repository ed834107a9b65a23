#pragma once
// Helpers shared by the simulator's tests.

#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "engine/core/action.h"
#include "engine/core/error.h"
#include "engine/core/segmentation.h"
#include "robot/sim/scene_json.h"
#include "robot/sim/sim_robot.h"
#include "tests/support/error_message.h"

namespace affmap::robot::sim::testing {

using affmap::testing::message_of;

inline Scene kitchen() { return load_scene(std::string(AFFMAP_SOURCE_DIR) + "/configs/scenes/kitchen.json"); }

/// An action at a world point with a world normal, in the robot's camera frame.
inline core::Action action_at(const SimRobot& robot, core::Primitive primitive,
                              const Eigen::Vector3f& world, const Eigen::Vector3f& normal) {
  core::Action action;
  action.primitive = primitive;
  const Eigen::Isometry3f camera_from_world = robot.world_from_camera().inverse(Eigen::Isometry);
  action.target = camera_from_world * world;
  action.normal = camera_from_world.linear() * normal;
  return action;
}

inline const SceneObject& object(const Scene& scene, const std::string& name) {
  const int i = scene.find(name);
  if (i < 0) throw Error("no object " + name);
  return scene.objects[static_cast<std::size_t>(i)];
}

inline const SceneObject& object(const SimRobot& robot, const std::string& name) { return object(robot.scene(), name); }

/// The most common of `labels` (object_labels()) over a segment's points; -1 for none.
inline int majority(const std::vector<int>& labels, const core::Segment& segment) {
  std::map<int, int> votes;
  for (const auto i : segment.point_indices) ++votes[labels[i]];
  int best = -1, count = 0;
  for (const auto& [label, n] : votes) {
    if (n > count) best = label, count = n;
  }
  return best;
}

}  // namespace affmap::robot::sim::testing
