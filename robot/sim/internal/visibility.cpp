#include "robot/sim/internal/visibility.h"

#include <cmath>

#include "robot/sim/virtual_kinect.h"

namespace affmap::robot::sim::internal {
namespace {

constexpr float kNear = 0.01f;  // metres from the part's surface

struct Candidate {
  std::size_t object;
  Eigen::AlignedBox3f box;  // grown by kNear
  std::vector<std::size_t> parts;
  std::vector<Eigen::Isometry3f> inverse;
};

std::vector<Candidate> candidates(const Scene& scene) {
  std::vector<Candidate> out;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    Candidate c{i, {}, {}, {}};
    for (std::size_t p = 0; p < o.parts.size(); ++p) {
      if (!o.parts[p].visible) continue;
      c.parts.push_back(p);
      c.inverse.push_back(o.part_pose(p).inverse(Eigen::Isometry));
      c.box.extend(o.part_world_box(p));
    }
    c.box.min().array() -= kNear;
    c.box.max().array() += kNear;
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

bool in_view(const Eigen::AlignedBox3f& world_box, int margin) {
  static const VirtualKinect kinect{KinectOptions{}};
  static const Eigen::Isometry3f camera_from_world = kinect.world_from_camera().inverse(Eigen::Isometry);
  const KinectOptions& o = kinect.options();
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3f corner = world_box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(k));
    const std::optional<Eigen::Vector2i> pixel = kinect.project(camera_from_world * corner);
    if (!pixel || pixel->x() < margin || pixel->y() < margin || pixel->x() >= o.width - margin ||
        pixel->y() >= o.height - margin) {
      return false;
    }
  }
  return true;
}

std::vector<std::vector<int>> pixels_per_part(const Scene& scene, std::uint64_t seed) {
  const VirtualKinect kinect{KinectOptions{}};
  const Frame frame = kinect.render(scene, 0.0, seed, 0);
  const std::vector<Candidate> all = candidates(scene);
  std::vector<std::vector<int>> out(scene.objects.size());
  for (std::size_t i = 0; i < scene.objects.size(); ++i) out[i].assign(scene.objects[i].parts.size(), 0);
  const Eigen::Isometry3f& world_from_camera = kinect.world_from_camera();
  for (const core::Point& point : frame.cloud.points) {
    if (!std::isfinite(point.z)) continue;
    const Eigen::Vector3f world = world_from_camera * Eigen::Vector3f(point.x, point.y, point.z);
    float best = kNear;
    const Candidate* owner = nullptr;
    std::size_t part = 0;
    for (const Candidate& c : all) {
      if (!c.box.contains(world)) continue;
      for (std::size_t k = 0; k < c.parts.size(); ++k) {
        const Shape& shape = scene.objects[c.object].parts[c.parts[k]].shape;
        const float d = std::abs(shape.signed_distance(c.inverse[k] * world));
        if (d < best) best = d, owner = &c, part = c.parts[k];
      }
    }
    if (owner) ++out[owner->object][part];
  }
  return out;
}

}  // namespace affmap::robot::sim::internal
