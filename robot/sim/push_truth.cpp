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
/// A push that moves no point of the object this far did not move it in any
/// way a sensor (or a person) can tell: a stroke stopped by a chain of
/// objects, a nudge of a few millimetres. Metres.
constexpr float kVisibleMove = 0.02f;

/// The largest displacement of a corner of the object's box between poses.
float largest_move(const SceneObject& object, const Eigen::Isometry3f& from, const Eigen::Isometry3f& to) {
  const Eigen::AlignedBox3f box = object.local_box();
  float largest = 0.0f;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3f c = box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(corner));
    largest = std::max(largest, (to * c - from * c).norm());
  }
  return largest;
}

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
    // Where the group is pushed: the member nearest its mean, and when that
    // push moves nothing, the two members farthest from it and from each
    // other (a group spans a face; a stroke at one end can meet an obstacle
    // that one at the other end misses).
    const Eigen::Vector3f mean = g.sum / static_cast<float>(g.members.size());
    const auto farthest_from = [&](const std::vector<std::size_t>& chosen) {
      std::size_t far = chosen.front();
      float best = -1.0f;
      for (const std::size_t i : g.members) {
        float d = std::numeric_limits<float>::infinity();
        for (const std::size_t c : chosen) d = std::min(d, (points[i].world - points[c].world).squaredNorm());
        if (d > best) best = d, far = i;
      }
      return far;
    };
    std::size_t nearest = g.members.front();
    float best = std::numeric_limits<float>::infinity();
    for (const std::size_t i : g.members) {
      const float d = (points[i].world - mean).squaredNorm();
      if (d < best) best = d, nearest = i;
    }
    const int object = std::get<0>(key);
    const SceneObject& original = scene.objects[static_cast<std::size_t>(object)];
    const auto moves = [&](std::size_t at) {
      Scene copy = scene;
      internal::Rng rng(internal::hash3(0x9057ULL, static_cast<std::uint64_t>(object),
                                        static_cast<std::uint64_t>(std::get<2>(key) + 1000)));
      const Effect effect = physics_.apply(copy, core::Primitive::push, points[at].world,
                                           g.normal_sum.normalized(), core::Arm::automatic, 0.0, rng);
      const bool moved = std::find(effect.moved.begin(), effect.moved.end(), original.name) != effect.moved.end();
      return moved &&
             largest_move(original, original.pose, copy.objects[static_cast<std::size_t>(object)].pose) >= kVisibleMove;
    };
    std::vector<std::size_t> tried{nearest};
    bool pushable = moves(nearest);
    for (int more = 0; more < 2 && !pushable && g.members.size() > tried.size(); ++more) {
      const std::size_t next = farthest_from(tried);
      if (std::find(tried.begin(), tried.end(), next) != tried.end()) break;
      tried.push_back(next);
      pushable = moves(next);
    }
    if (!pushable) continue;
    for (const std::size_t i : g.members) truth[i] = 1;
  }
  return truth;
}

}  // namespace affmap::robot::sim
