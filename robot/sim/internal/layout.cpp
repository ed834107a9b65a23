#include "robot/sim/internal/layout.h"

#include <cmath>

#include "robot/sim/internal/draws.h"
#include "robot/sim/internal/visibility.h"

namespace affmap::robot::sim::internal {
namespace {

constexpr int kViewMargin = 4;  // pixels

Eigen::Vector2f turned(const Eigen::Vector2f& v, float yaw_deg) {
  const float a = yaw_deg * 3.14159265358979f / 180.0f;
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

}  // namespace

Eigen::Vector3f PlacedGroup::position(std::size_t i) const {
  const Member& m = group.members[i];
  const Eigen::Vector2f xy_world = xy + turned(m.offset.head<2>(), yaw);
  // What stands on another movable object starts 0.3 mm above it: two free
  // boxes in exact face contact can give MuJoCo a deep false contact (a
  // brick exactly on a tray's floor "interpenetrated" it by 118 mm).
  const float drop = m.on >= 0 ? 0.0003f * static_cast<float>(m.on + 1) : 0.0f;
  return {xy_world.x(), xy_world.y(), kTableTop + m.offset.z() + drop};
}

float PlacedGroup::member_yaw(std::size_t i) const {
  float a = yaw + group.members[i].yaw;
  while (a > 180.0f) a -= 360.0f;
  while (a <= -180.0f) a += 360.0f;
  return a;
}

std::size_t Layout::objects() const {
  std::size_t n = 0;
  for (const PlacedGroup& g : groups_) n += g.size();
  return n;
}

bool Layout::free_at(const Group& group, const Eigen::Vector2f& xy, float yaw,
                     std::vector<Eigen::AlignedBox2f>* boxes) const {
  boxes->clear();
  PlacedGroup probe{group, xy, yaw};
  for (std::size_t i = 0; i < group.members.size(); ++i) {
    const Member& m = group.members[i];
    const Eigen::Vector3f at = probe.position(i);
    const Eigen::AlignedBox2f box = footprint(m.thing.box(), at.head<2>(), probe.member_yaw(i));
    if (!fixtures_.region.contains(box)) return false;
    const float bottom = at.z() + m.thing.box().min().z(), top = at.z() + m.thing.box().max().z();
    if (!in_view(Eigen::AlignedBox3f(Eigen::Vector3f(box.min().x(), box.min().y(), bottom),
                                     Eigen::Vector3f(box.max().x(), box.max().y(), top)),
                 kViewMargin)) {
      return false;
    }
    Eigen::AlignedBox2f apart = box;
    apart.min().array() -= gap_;
    apart.max().array() += gap_;
    for (const auto& other : taken_) {
      if (apart.intersects(other)) return false;
    }
    for (const auto& other : fixtures_.keep_out) {
      if (box.intersects(other)) return false;
    }
    if (m.offset.z() + m.thing.box().max().z() >= kTall) {
      for (const auto& other : fixtures_.keep_out_tall) {
        if (box.intersects(other)) return false;
      }
    }
    boxes->push_back(box);
  }
  return true;
}

bool Layout::place(Group group, Rng& rng, int tries) {
  std::vector<Eigen::AlignedBox2f> boxes;
  const Eigen::AlignedBox2f& r = fixtures_.region;
  for (int attempt = 0; attempt < tries; ++attempt) {
    const Eigen::Vector2f xy(uniform(rng, r.min().x(), r.max().x()), uniform(rng, r.min().y(), r.max().y()));
    const float yaw = group.yaw_centre + uniform(rng, -group.yaw_spread, group.yaw_spread);
    if (!free_at(group, xy, yaw, &boxes)) continue;
    taken_.insert(taken_.end(), boxes.begin(), boxes.end());
    groups_.push_back({std::move(group), xy, yaw});
    return true;
  }
  return false;
}

}  // namespace affmap::robot::sim::internal
