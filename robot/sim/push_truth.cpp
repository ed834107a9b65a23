#include "robot/sim/push_truth.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include <Eigen/Geometry>

#include "robot/sim/internal/hash.h"

namespace affmap::robot::sim {
namespace {

constexpr float kBinRadians = 15.0f * 3.14159265f / 180.0f;

PhysicsOptions unbounded_reach(PhysicsOptions options) {
  options.min_reach = 0.0;
  options.max_reach = 2.0;
  return options;
}

/// Outward normal of the part at a world point on (or near) its surface.
Eigen::Vector3f world_normal(const SceneObject& object, std::size_t part, const Eigen::Vector3f& world) {
  const Eigen::Isometry3f pose = object.part_pose(part);
  return pose.linear() * object.parts[part].shape.normal_at(pose.inverse(Eigen::Isometry) * world);
}

/// Points decided by one push: the object, top face or not, stroke direction bin.
using Key = std::tuple<int, bool, int>;

struct Group {
  std::vector<std::size_t> members;
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal_sum = Eigen::Vector3f::Zero();
};

}  // namespace

PushTruth::PushTruth(const PhysicsOptions& options) : physics_(unbounded_reach(options)) {}

std::vector<std::uint8_t> PushTruth::evaluate(const Scene& scene,
                                              const std::vector<SurfacePoint>& points) const {
  std::vector<std::uint8_t> truth(points.size(), 0);
  std::map<Key, Group> groups;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SurfacePoint& p = points[i];
    if (p.object < 0 || !scene.objects[static_cast<std::size_t>(p.object)].pushable) continue;
    const SceneObject& object = scene.objects[static_cast<std::size_t>(p.object)];
    const Eigen::Vector3f n = world_normal(object, p.part, p.world);
    const Eigen::Vector2f d = push_stroke_direction(p.world, n);
    const int bin = static_cast<int>(std::floor(std::atan2(d.y(), d.x()) / kBinRadians));
    Group& g = groups[{p.object, push_is_on_top(n), bin}];
    g.members.push_back(i);
    g.sum += p.world;
    g.normal_sum += n;
  }
  for (const auto& [key, g] : groups) {
    const Eigen::Vector3f mean = g.sum / static_cast<float>(g.members.size());
    std::size_t nearest = g.members.front();
    float best = std::numeric_limits<float>::infinity();
    for (const std::size_t i : g.members) {
      const float d = (points[i].world - mean).squaredNorm();
      if (d < best) best = d, nearest = i;
    }
    const int object = std::get<0>(key);
    Scene copy = scene;
    internal::Rng rng(internal::hash3(0x9057ULL, static_cast<std::uint64_t>(object),
                                      static_cast<std::uint64_t>(std::get<2>(key) + 1000)));
    const Effect effect = physics_.apply(copy, core::Primitive::push, points[nearest].world,
                                         g.normal_sum.normalized(), core::Arm::automatic, 0.0, rng);
    const std::string& name = scene.objects[static_cast<std::size_t>(object)].name;
    const bool moved = std::find(effect.moved.begin(), effect.moved.end(), name) != effect.moved.end();
    if (!moved) continue;
    for (const std::size_t i : g.members) truth[i] = 1;
  }
  return truth;
}

}  // namespace affmap::robot::sim
