#include "robot/sim/scene_object.h"

#include <cmath>
#include <map>
#include <vector>

namespace affmap::robot::sim {

std::string_view to_string(Texture texture) {
  switch (texture) {
    case Texture::none: return "none";
    case Texture::wood: return "wood";
    case Texture::speckle: return "speckle";
  }
  return "none";
}

std::string_view to_string(PartRole role) {
  switch (role) {
    case PartRole::body: return "body";
    case PartRole::cap: return "cap";
    case PartRole::status: return "status";
  }
  return "body";
}

Eigen::AlignedBox3f transformed_box(const Shape& shape, const Eigen::Isometry3f& pose) {
  // The box of the eight corners: centre ± |R| h, without visiting them.
  const Eigen::Vector3f reach = pose.linear().cwiseAbs() * shape.half_extents();
  const Eigen::Vector3f centre = pose.translation();
  return Eigen::AlignedBox3f(centre - reach, centre + reach);
}

Eigen::AlignedBox3f SceneObject::local_box() const {
  Eigen::AlignedBox3f box;
  for (const Part& part : parts) box.extend(transformed_box(part.shape, part.pose));
  return box;
}

Eigen::AlignedBox3f SceneObject::world_box() const {
  Eigen::AlignedBox3f box;
  for (std::size_t i = 0; i < parts.size(); ++i) box.extend(part_world_box(i));
  return box;
}

Eigen::AlignedBox3f SceneObject::part_world_box(std::size_t i) const {
  return transformed_box(parts[i].shape, part_pose(i));
}

float SceneObject::signed_distance(const Eigen::Vector3f& world, std::size_t* part_index) const {
  float best = Shape::kMiss;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Eigen::Vector3f local = part_pose(i).inverse(Eigen::Isometry) * world;
    const float d = parts[i].shape.signed_distance(local);
    if (d < best) {
      best = d;
      if (part_index) *part_index = i;
    }
  }
  return best;
}

bool SceneObject::has_cap() const {
  for (const Part& part : parts) {
    if (part.role == PartRole::cap) return true;
  }
  return false;
}

bool SceneObject::round_about_vertical() const {
  const auto mm = [](float v) { return static_cast<long>(std::lround(1000.0f * v)); };
  std::map<std::vector<long>, int> rings;
  std::vector<std::vector<long>> off_axis;
  bool any = false, square_floor = false;
  for (const Part& part : parts) {
    if (!part.visible) continue;
    any = true;
    const Eigen::Vector3f at = part.pose.translation();
    const float radius = at.head<2>().norm();
    const ShapeKind kind = part.shape.kind();
    const bool upright = kind == ShapeKind::sphere || std::abs(part.pose.linear()(2, 2)) > 0.999f;
    if (kind != ShapeKind::box && upright && radius < 0.003f) continue;
    const Eigen::Vector3f& h = part.shape.half_extents();
    if (kind == ShapeKind::box && upright && radius < 0.003f && std::abs(h.x() - h.y()) < 0.001f) {
      square_floor = true;
      continue;
    }
    std::vector<long> key = {static_cast<long>(kind), mm(h.x()), mm(h.y()), mm(h.z()), mm(at.z()), mm(radius)};
    ++rings[key];
    off_axis.push_back(std::move(key));
  }
  for (const std::vector<long>& key : off_axis) {
    if (rings[key] < 6) return false;
  }
  if (square_floor && off_axis.empty()) return false;  // a square box alone is not round
  return any;
}

}  // namespace affmap::robot::sim
