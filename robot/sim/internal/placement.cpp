#include "robot/sim/internal/placement.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace affmap::robot::sim::internal {
namespace {

constexpr float kPenetration = 0.001f;

bool overlap(const Eigen::AlignedBox3f& a, const Eigen::AlignedBox3f& b) {
  const Eigen::AlignedBox3f common = a.intersection(b);
  return !common.isEmpty() && (common.sizes().array() > kPenetration).all();
}

}  // namespace

float fixed_surface_below(const Scene& scene, const Eigen::Vector2f& xy, float z_max) {
  float best = -std::numeric_limits<float>::infinity();
  for (const SceneObject& object : scene.objects) {
    if (!object.fixed) continue;
    for (std::size_t p = 0; p < object.parts.size(); ++p) {
      if (!object.parts[p].collides) continue;
      const Eigen::AlignedBox3f box = object.part_world_box(p);
      const bool under = xy.x() >= box.min().x() && xy.x() <= box.max().x() &&
                         xy.y() >= box.min().y() && xy.y() <= box.max().y();
      if (under && box.max().z() <= z_max + 0.005f) best = std::max(best, box.max().z());
    }
  }
  return best;
}

float highest_top(const Scene& scene, const Eigen::Vector2f& xy, float radius) {
  float best = -std::numeric_limits<float>::infinity();
  for (const SceneObject& object : scene.objects) {
    for (std::size_t p = 0; p < object.parts.size(); ++p) {
      if (!object.parts[p].collides) continue;
      const Eigen::AlignedBox3f box = object.part_world_box(p);
      const Eigen::Vector2f lo = box.min().head<2>(), hi = box.max().head<2>();
      const Eigen::Vector2f nearest = xy.cwiseMax(lo).cwiseMin(hi);
      if ((nearest - xy).norm() <= radius) best = std::max(best, box.max().z());
    }
  }
  return best;
}

float footprint_radius(const SceneObject& object) {
  const Eigen::Vector3f size = object.local_box().sizes();
  return 0.25f * (size.x() + size.y());
}

bool near_fixed(const Scene& scene, int i, float margin) {
  const SceneObject& mover = scene.objects[static_cast<std::size_t>(i)];
  const float base = mover.world_box().min().z();
  for (std::size_t p = 0; p < mover.parts.size(); ++p) {
    if (!mover.parts[p].collides) continue;
    Eigen::AlignedBox3f box = mover.part_world_box(p);
    box.min().head<2>().array() -= margin;
    box.max().head<2>().array() += margin;
    for (const SceneObject& fixed : scene.objects) {
      if (!fixed.fixed) continue;
      for (std::size_t q = 0; q < fixed.parts.size(); ++q) {
        if (!fixed.parts[q].collides) continue;
        const Eigen::AlignedBox3f other = fixed.part_world_box(q);
        if (other.max().z() <= base + 0.003f) continue;  // the surface it stands on
        if (overlap(box, other)) return true;
      }
    }
  }
  return false;
}

bool overlaps_any(const Scene& scene, int i) {
  const Eigen::AlignedBox3f box = scene.objects[static_cast<std::size_t>(i)].world_box();
  const float base = box.min().z();
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    if (static_cast<int>(j) == i) continue;
    const Eigen::AlignedBox3f other = scene.objects[j].world_box();
    if (scene.objects[j].fixed && other.max().z() <= base + 0.003f) continue;
    if (overlap(box, other)) return true;
  }
  return false;
}

bool free_place(Scene& scene, int i, float surface, float margin, Rng& rng) {
  SceneObject& object = scene.objects[static_cast<std::size_t>(i)];
  const float r = footprint_radius(object);
  const Workspace& w = scene.workspace;
  for (int attempt = 0; attempt < 200; ++attempt) {
    const float x = static_cast<float>(rng.uniform(w.min.x() + r, std::max(w.min.x() + r, w.max.x() - r)));
    const float y = static_cast<float>(rng.uniform(w.min.y() + r, std::max(w.min.y() + r, w.max.y() - r)));
    const float yaw = static_cast<float>(rng.uniform(-3.14159265, 3.14159265));
    object.pose = Eigen::Translation3f(x, y, surface) * Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ());
    // The base at the surface, whatever the parts' lowest point.
    object.pose.translation().z() += surface - object.world_box().min().z() + 0.001f;
    if (fixed_surface_below(scene, {x, y}, surface) < surface - 0.001f) continue;
    if (!overlaps_any(scene, i) && !near_fixed(scene, i, margin)) return true;
  }
  return false;
}

}  // namespace affmap::robot::sim::internal
