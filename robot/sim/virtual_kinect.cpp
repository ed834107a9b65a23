#include "robot/sim/virtual_kinect.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "robot/sim/internal/hash.h"
#include "robot/sim/internal/pixel_noise.h"
#include "robot/sim/internal/surface.h"

namespace affmap::robot::sim {
namespace {

constexpr float kNear = 0.02f;  // metres; nothing is rendered closer
constexpr float kInf = std::numeric_limits<float>::infinity();

/// One part in the camera's terms: rays are cast in the part's frame.
struct PreparedPart {
  const Part* part = nullptr;
  Eigen::Matrix3f part_from_camera;  // rotation
  Eigen::Vector3f camera_in_part;    // the optical centre in the part frame
  Eigen::Matrix3f world_from_part;   // rotation, for shading
  int u0 = 0, u1 = -1, v0 = 0, v1 = -1;  // inclusive pixel rectangle
};

/// The image rectangle covered by the part's bounding box (the whole image
/// when a corner is behind the camera).
void bound(const KinectOptions& o, const Shape& shape, const Eigen::Isometry3f& camera_from_part,
           PreparedPart& out) {
  const Eigen::Vector3f h = shape.half_extents();
  float umin = kInf, umax = -kInf, vmin = kInf, vmax = -kInf;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3f p = camera_from_part * Eigen::Vector3f((c & 1) ? h.x() : -h.x(),
                                                                 (c & 2) ? h.y() : -h.y(),
                                                                 (c & 4) ? h.z() : -h.z());
    if (p.z() < kNear) {
      out.u0 = 0, out.u1 = o.width - 1, out.v0 = 0, out.v1 = o.height - 1;
      return;
    }
    const float u = static_cast<float>(o.fx) * p.x() / p.z() + static_cast<float>(o.cx);
    const float v = static_cast<float>(o.fy) * p.y() / p.z() + static_cast<float>(o.cy);
    umin = std::min(umin, u), umax = std::max(umax, u);
    vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  }
  out.u0 = std::max(0, static_cast<int>(std::floor(umin)));
  out.u1 = std::min(o.width - 1, static_cast<int>(std::ceil(umax)));
  out.v0 = std::max(0, static_cast<int>(std::floor(vmin)));
  out.v1 = std::min(o.height - 1, static_cast<int>(std::ceil(vmax)));
}

std::vector<PreparedPart> prepare(const Scene& scene, const KinectOptions& o,
                                  const Eigen::Isometry3f& world_from_camera) {
  std::vector<PreparedPart> parts;
  const Eigen::Isometry3f camera_from_world = world_from_camera.inverse(Eigen::Isometry);
  for (const SceneObject& object : scene.objects) {
    for (std::size_t i = 0; i < object.parts.size(); ++i) {
      if (!object.parts[i].visible) continue;
      const Eigen::Isometry3f world_from_part = object.part_pose(i);
      const Eigen::Isometry3f camera_from_part = camera_from_world * world_from_part;
      const Eigen::Isometry3f part_from_camera = camera_from_part.inverse(Eigen::Isometry);
      PreparedPart p;
      p.part = &object.parts[i];
      p.part_from_camera = part_from_camera.linear();
      p.camera_in_part = part_from_camera.translation();
      p.world_from_part = world_from_part.linear();
      bound(o, object.parts[i].shape, camera_from_part, p);
      if (p.u0 <= p.u1 && p.v0 <= p.v1) parts.push_back(p);
    }
  }
  return parts;
}

/// Z-buffer pass: the nearest part per pixel. Rays are (a, b, 1) in the
/// camera frame, so the hit parameter is the depth z itself.
void cast(const PreparedPart& p, const KinectOptions& o, std::vector<float>& depth,
          std::vector<int>& owner, int index) {
  const Eigen::Vector3f step = p.part_from_camera.col(0) * static_cast<float>(1.0 / o.fx);
  for (int v = p.v0; v <= p.v1; ++v) {
    const float a0 = static_cast<float>((p.u0 - o.cx) / o.fx);
    const float b = static_cast<float>((v - o.cy) / o.fy);
    Eigen::Vector3f dir = p.part_from_camera * Eigen::Vector3f(a0, b, 1.0f);
    std::size_t pixel = static_cast<std::size_t>(v) * o.width + p.u0;
    for (int u = p.u0; u <= p.u1; ++u, ++pixel, dir += step) {
      const float t = p.part->shape.intersect(p.camera_in_part, dir, kNear);
      if (t < depth[pixel]) {
        depth[pixel] = t;
        owner[pixel] = index;
      }
    }
  }
}

/// The largest clean-depth jump to a 4-neighbour (a missing neighbour counts
/// as the far end of the range) and that neighbour's depth.
float edge_partner(const std::vector<float>& depth, int u, int v, int w, int h, float far,
                   float* jump) {
  const float z = depth[static_cast<std::size_t>(v) * w + u];
  float best = z;
  *jump = 0.0f;
  const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
  for (int k = 0; k < 4; ++k) {
    const int x = u + du[k], y = v + dv[k];
    if (x < 0 || y < 0 || x >= w || y >= h) continue;
    float zn = depth[static_cast<std::size_t>(y) * w + x];
    if (!std::isfinite(zn)) zn = far;
    if (std::abs(zn - z) > *jump) *jump = std::abs(zn - z), best = zn;
  }
  return best;
}

}  // namespace

VirtualKinect::VirtualKinect(const KinectOptions& options) : options_(options) {
  options_.validate();
  world_from_camera_ = options_.world_from_camera();
}

std::optional<Eigen::Vector2i> VirtualKinect::project(const Eigen::Vector3f& p) const {
  if (p.z() <= kNear) return std::nullopt;
  const long u = std::lround(options_.fx * p.x() / p.z() + options_.cx);
  const long v = std::lround(options_.fy * p.y() / p.z() + options_.cy);
  if (u < 0 || v < 0 || u >= options_.width || v >= options_.height) return std::nullopt;
  return Eigen::Vector2i(static_cast<int>(u), static_cast<int>(v));
}

Frame VirtualKinect::render(const Scene& scene, double time, std::uint64_t seed,
                            std::uint64_t frame_index) const {
  const KinectOptions& o = options_;
  const std::size_t size = static_cast<std::size_t>(o.width) * o.height;
  const std::vector<PreparedPart> parts = prepare(scene, o, world_from_camera_);
  std::vector<float> depth(size, kInf);
  std::vector<int> owner(size, -1);
  for (std::size_t i = 0; i < parts.size(); ++i) cast(parts[i], o, depth, owner, static_cast<int>(i));

  Frame frame;
  frame.cloud.width = static_cast<std::uint32_t>(o.width);
  frame.cloud.height = static_cast<std::uint32_t>(o.height);
  frame.cloud.points.resize(size);
  frame.image = core::Image(o.width, o.height);
  const internal::PixelNoise noise(o.noise);
  const core::Rgb status = scene.status_colour(time);
  const float inv_fx = static_cast<float>(1.0 / o.fx), inv_fy = static_cast<float>(1.0 / o.fy);
  const std::uint64_t key = internal::mix64(seed ^ internal::mix64(frame_index));
  for (int v = 0; v < o.height; ++v) {
    const float b = (static_cast<float>(v) - static_cast<float>(o.cy)) * inv_fy;
    for (int u = 0; u < o.width; ++u) {
      const std::size_t pixel = static_cast<std::size_t>(v) * o.width + u;
      if (owner[pixel] < 0) continue;  // nothing along the ray: black, missing
      const PreparedPart& p = parts[owner[pixel]];
      const float a = (static_cast<float>(u) - static_cast<float>(o.cx)) * inv_fx;
      const Eigen::Vector3f ray(a, b, 1.0f);
      const float z_clean = depth[pixel];
      const Eigen::Vector3f local = p.camera_in_part + z_clean * (p.part_from_camera * ray);
      const Eigen::Vector3f normal = p.part->shape.normal_at(local);
      const float cos_incidence =
          std::abs((p.part_from_camera.transpose() * normal).dot(ray)) / std::sqrt(a * a + b * b + 1.0f);
      // Three hashes per pixel: colour; the missing/flying decisions; depth noise.
      const std::uint64_t h_colour = internal::mix64(key ^ pixel);
      const std::uint64_t h_drop = internal::mix64(h_colour + 1);
      const core::Rgb base = p.part->role == PartRole::status ? status : p.part->colour;
      const float light = internal::texture_factor(p.part->texture, local) *
                          internal::shade(p.world_from_part * normal);
      const core::Rgb colour = noise.colour(base, light, h_colour);
      frame.image.set(u, v, colour);
      core::Point& point = frame.cloud.points[pixel];
      point.r = colour.r, point.g = colour.g, point.b = colour.b;
      const float luminance = (0.2126f * base.r + 0.7152f * base.g + 0.0722f * base.b) * light / 255.0f;
      if (noise.missing(z_clean, cos_incidence, luminance, h_drop)) continue;
      float jump = 0.0f;
      const float partner = edge_partner(depth, u, v, o.width, o.height, noise.max_range(), &jump);
      const float z = noise.depth(z_clean, partner, jump, h_drop, internal::mix64(h_colour + 2));
      point.x = a * z, point.y = b * z, point.z = z;
    }
  }
  return frame;
}

}  // namespace affmap::robot::sim
