#include "robot/sim/scene_check.h"

#include <algorithm>
#include <cmath>

#include "robot/sim/world.h"

namespace affmap::robot::sim {

SceneCheck check_scene(const Scene& scene, const PhysicsOptions& options) {
  const World world(scene, options);
  SceneCheck out;
  out.objects = scene.objects.size();
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& object = scene.objects[i];
    out.parts += object.parts.size();
    for (const Part& part : object.parts) out.colliding_parts += part.collides ? 1 : 0;
    if (object.fixed) continue;
    ++out.movable;
    const Eigen::Isometry3d now = world.pose(i);
    const Eigen::Isometry3d was = object.pose.cast<double>();
    const double moved = (now.translation() - was.translation()).norm();
    const double cosine = std::clamp(0.5 * ((was.linear().transpose() * now.linear()).trace() - 1.0), -1.0, 1.0);
    if (out.most_moved.empty() || moved > out.moved) {
      out.most_moved = object.name;
      out.moved = moved;
      out.turned = std::acos(cosine) * 180.0 / 3.14159265358979;
    }
  }
  return out;
}

}  // namespace affmap::robot::sim
