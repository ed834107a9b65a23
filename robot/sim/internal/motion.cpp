#include "robot/sim/internal/motion.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace affmap::robot::sim::internal {
namespace {

constexpr float kStep = 0.002f;       // sweep resolution, metres
constexpr float kSlideStep = 0.004f;  // collision check resolution, metres
constexpr float kPenetration = 0.001f;
constexpr float kPinnedMargin = kSlideStep + 0.002f;  // closer to a fixed object than a slide step

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

std::vector<int> group_of(const Scene& scene, int i) {
  std::vector<int> group = scene.riders(i);
  group.insert(group.begin(), i);
  return group;
}

/// Whether any part of the group, its box grown by `margin` (metres),
/// penetrates a fixed part that is not below it.
bool blocked(const Scene& scene, const std::vector<int>& group, float margin = 0.0f) {
  // Fixed parts do not move: their boxes once per call, not once per mover part.
  thread_local std::vector<Eigen::AlignedBox3f> fixed_parts;
  fixed_parts.clear();
  for (const SceneObject& fixed : scene.objects) {
    if (!fixed.fixed) continue;
    for (std::size_t q = 0; q < fixed.parts.size(); ++q) fixed_parts.push_back(fixed.part_world_box(q));
  }
  for (const int g : group) {
    const SceneObject& mover = scene.objects[g];
    thread_local std::vector<Eigen::AlignedBox3f> part_boxes;
    part_boxes.clear();
    Eigen::AlignedBox3f whole;
    for (std::size_t p = 0; p < mover.parts.size(); ++p) {
      part_boxes.push_back(mover.part_world_box(p));
      whole.extend(part_boxes.back());
    }
    const float base = whole.min().z();
    for (std::size_t p = 0; p < mover.parts.size(); ++p) {
      Eigen::AlignedBox3f box = part_boxes[p];
      box.min().head<2>().array() -= margin;
      box.max().head<2>().array() += margin;
      for (const Eigen::AlignedBox3f& other : fixed_parts) {
        if (other.max().z() <= base + 0.003f) continue;  // the surface it stands on
        const Eigen::AlignedBox3f common = box.intersection(other);
        if (!common.isEmpty() && (common.sizes().array() > kPenetration).all()) return true;
      }
    }
  }
  return false;
}

/// Whether a part of `a` penetrates a part of `b` (bounding boxes, by more
/// than kPenetration on every axis).
bool penetrates(const SceneObject& a, const SceneObject& b) {
  if (!a.world_box().intersects(b.world_box())) return false;
  for (std::size_t p = 0; p < a.parts.size(); ++p) {
    const Eigen::AlignedBox3f box = a.part_world_box(p);
    for (std::size_t q = 0; q < b.parts.size(); ++q) {
      const Eigen::AlignedBox3f common = box.intersection(b.part_world_box(q));
      if (!common.isEmpty() && (common.sizes().array() > kPenetration).all()) return true;
    }
  }
  return false;
}

/// Movable objects (not of i's group, not under i) that the group
/// penetrates, except those in `ignore`.
std::vector<int> movables_touched(const Scene& scene, int i, const std::vector<int>& group,
                                  const std::vector<int>& ignore = {}) {
  std::vector<int> out;
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    const int jj = static_cast<int>(j);
    if (scene.objects[j].fixed || contains(group, jj) || contains(ignore, jj) || scene.rests_on(i, jj)) {
      continue;
    }
    for (const int g : group) {
      if (penetrates(scene.objects[g], scene.objects[j])) {
        out.push_back(jj);
        break;
      }
    }
  }
  return out;
}

Eigen::Vector2f centre_xy(const SceneObject& object) {
  return object.world_box().center().head<2>();
}

/// Moves the group down (or up) so that object i's lowest point is at `z`.
void rest_at(Scene& scene, int i, float z) {
  const float dz = z - scene.objects[i].world_box().min().z();
  for (const int g : group_of(scene, i)) scene.objects[g].pose.translation().z() += dz;
}

/// The object under i's centre whose top is the highest not above i's
/// bottom (+1 cm), ignoring i's own group; -1 when none.
int support_under(const Scene& scene, int i) {
  const std::vector<int> group = group_of(scene, i);
  const Eigen::Vector2f xy = centre_xy(scene.objects[i]);
  const float bottom = scene.objects[i].world_box().min().z();
  int best = -1;
  float best_top = -std::numeric_limits<float>::infinity();
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    if (contains(group, static_cast<int>(j))) continue;
    const Eigen::AlignedBox3f box = scene.objects[j].world_box();
    const bool under = xy.x() >= box.min().x() && xy.x() <= box.max().x() &&
                       xy.y() >= box.min().y() && xy.y() <= box.max().y();
    if (under && box.max().z() <= bottom + 0.01f && box.max().z() > best_top) {
      best = static_cast<int>(j);
      best_top = box.max().z();
    }
  }
  return best;
}

bool still_supported(const Scene& scene, int i) {
  const int s = scene.objects[i].support;
  if (s < 0) return false;
  const Eigen::AlignedBox3f box = scene.objects[s].world_box();
  const Eigen::Vector2f xy = centre_xy(scene.objects[i]);
  return xy.x() >= box.min().x() - 0.005f && xy.x() <= box.max().x() + 0.005f &&
         xy.y() >= box.min().y() - 0.005f && xy.y() <= box.max().y() + 0.005f;
}

/// A movable object other than i's support and i's pile that i overlaps, or -1.
int overlapped(const Scene& scene, int i) {
  const std::vector<int> touched = movables_touched(scene, i, group_of(scene, i));
  return touched.empty() ? -1 : touched.front();
}

/// What falls next to another object slides off it: i moves away in 5 mm
/// steps (at most 20 cm) until it overlaps nothing.
void separate(Scene& scene, int i) {
  for (int step = 0; step < 40; ++step) {
    const int j = overlapped(scene, i);
    if (j < 0) return;
    Eigen::Vector2f away = centre_xy(scene.objects[i]) - centre_xy(scene.objects[j]);
    away = away.norm() > 1e-6f ? Eigen::Vector2f(away.normalized()) : Eigen::Vector2f::UnitX();
    if (slide(scene, i, away * 0.005f, 0.0f, 0) < 1.0f) return;  // against a fixed object
  }
}

void drop(Scene& scene, int i) {
  const int s = support_under(scene, i);
  scene.objects[i].support = s;
  rest_at(scene, i, s >= 0 ? scene.objects[s].world_box().max().z() : 0.0f);
  separate(scene, i);
}

bool overlaps_any(const Scene& scene, int i) {
  const Eigen::AlignedBox3f box = scene.objects[i].world_box();
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    if (static_cast<int>(j) == i || static_cast<int>(j) == scene.objects[i].support) continue;
    const Eigen::AlignedBox3f common = box.intersection(scene.objects[j].world_box());
    if (!common.isEmpty() && (common.sizes().array() > kPenetration).all()) return true;
  }
  return false;
}

/// The experimenter's reset: upright, random yaw, random free place.
bool put_back(Scene& scene, int i, float surface, Rng& rng) {
  SceneObject& object = scene.objects[i];
  const float r = footprint_radius(object);
  const Workspace& w = scene.workspace;
  for (int attempt = 0; attempt < 200; ++attempt) {
    const float x = static_cast<float>(rng.uniform(w.min.x() + r, std::max(w.min.x() + r, w.max.x() - r)));
    const float y = static_cast<float>(rng.uniform(w.min.y() + r, std::max(w.min.y() + r, w.max.y() - r)));
    const float yaw = static_cast<float>(rng.uniform(-3.14159265, 3.14159265));
    object.pose = Eigen::Translation3f(x, y, surface) * Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ());
    rest_at(scene, i, surface);
    object.support = support_under(scene, i);
    if (object.support >= 0 && scene.objects[object.support].fixed && !overlaps_any(scene, i) &&
        !blocked(scene, {i}, kPinnedMargin)) {
      return true;
    }
  }
  return false;
}

}  // namespace

Contact sweep(const Scene& scene, const Eigen::Vector3f& a, const Eigen::Vector3f& b, float radius,
              const std::vector<int>& ignore) {
  std::vector<Eigen::AlignedBox3f> boxes;
  for (const SceneObject& object : scene.objects) {
    Eigen::AlignedBox3f box = object.world_box();
    box.min().array() -= radius;
    box.max().array() += radius;
    boxes.push_back(box);
  }
  const float length = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length / kStep)));
  for (int k = 0; k <= steps; ++k) {
    const float s = length * static_cast<float>(k) / static_cast<float>(steps);
    const Eigen::Vector3f c = a + (b - a) * (static_cast<float>(k) / static_cast<float>(steps));
    Contact best;
    float best_depth = std::numeric_limits<float>::infinity();
    for (std::size_t j = 0; j < scene.objects.size(); ++j) {
      if (!boxes[j].contains(c) || contains(ignore, static_cast<int>(j))) continue;
      std::size_t part = 0;
      const float d = scene.objects[j].signed_distance(c, &part);
      if (d < radius && d < best_depth) {
        best = Contact{static_cast<int>(j), part, s, c};
        best_depth = d;
      }
    }
    if (best.object >= 0) return best;
  }
  return {};
}

float fixed_surface_below(const Scene& scene, const Eigen::Vector2f& xy, float z_max) {
  float best = -std::numeric_limits<float>::infinity();
  for (const SceneObject& object : scene.objects) {
    if (!object.fixed) continue;
    for (std::size_t p = 0; p < object.parts.size(); ++p) {
      const Eigen::AlignedBox3f box = object.part_world_box(p);
      const bool under = xy.x() >= box.min().x() && xy.x() <= box.max().x() &&
                         xy.y() >= box.min().y() && xy.y() <= box.max().y();
      if (under && box.max().z() <= z_max + 0.005f) best = std::max(best, box.max().z());
    }
  }
  return best;
}

float footprint_radius(const SceneObject& object) {
  const Eigen::Vector3f size = object.local_box().sizes();
  return 0.25f * (size.x() + size.y());
}

float slide(Scene& scene, int i, const Eigen::Vector2f& delta, float yaw, int knock_depth) {
  const std::vector<int> group = group_of(scene, i);
  std::vector<Eigen::Isometry3f> start;
  for (const int g : group) start.push_back(scene.objects[g].pose);
  const Eigen::Vector3f pivot = scene.objects[i].pose.translation();
  const int steps = std::max({1, static_cast<int>(std::ceil(delta.norm() / kSlideStep)),
                              static_cast<int>(std::ceil(std::abs(yaw) / 0.05f))});
  auto place = [&](float f) {
    const Eigen::Isometry3f motion =
        Eigen::Translation3f(pivot + Eigen::Vector3f(delta.x(), delta.y(), 0.0f) * f) *
        Eigen::AngleAxisf(yaw * f, Eigen::Vector3f::UnitZ()) * Eigen::Translation3f(-pivot);
    for (std::size_t g = 0; g < group.size(); ++g) scene.objects[group[g]].pose = motion * start[g];
  };
  // Objects already in contact at the start (resting side by side) do not
  // stop the motion.
  const std::vector<int> resting = movables_touched(scene, i, group);
  for (int k = 1; k <= steps; ++k) {
    const float f = static_cast<float>(k) / static_cast<float>(steps);
    const float back = static_cast<float>(k - 1) / static_cast<float>(steps);
    place(f);
    if (blocked(scene, group)) {
      place(back);
      return back;
    }
    const std::vector<int> hit = movables_touched(scene, i, group, resting);
    if (hit.empty()) continue;
    // The neighbour is knocked along with the rest of the motion, then this
    // object follows as far as the neighbour went.
    place(back);
    if (knock_depth > 0) slide(scene, hit.front(), delta * (1.0f - back), 0.0f, knock_depth - 1);
    place(f);
    if (!movables_touched(scene, i, group, resting).empty()) {
      place(back);
      return back;
    }
  }
  return 1.0f;
}

void topple(Scene& scene, int i, const Eigen::Vector2f& direction) {
  const Eigen::Vector3f d(direction.x(), direction.y(), 0.0f);
  const Eigen::AlignedBox3f box = scene.objects[i].world_box();
  const Eigen::Vector3f half = 0.5f * box.sizes();
  const Eigen::Vector3f pivot(box.center().x() + d.x() * half.x(), box.center().y() + d.y() * half.y(),
                              box.min().z());
  const Eigen::Vector3f axis = Eigen::Vector3f::UnitZ().cross(d).normalized();
  const Eigen::Isometry3f motion = Eigen::Translation3f(pivot) *
                                   Eigen::AngleAxisf(1.5707963f, axis) * Eigen::Translation3f(-pivot);
  for (const int r : scene.riders(i)) {
    scene.objects[r].pose = motion * scene.objects[r].pose;
    scene.objects[r].support = -1;
  }
  scene.objects[i].pose = motion * scene.objects[i].pose;
  rest_at(scene, i, pivot.z());
}

void drop_unsupported(Scene& scene) {
  for (int pass = 0; pass < 4; ++pass) {
    bool changed = false;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const int ii = static_cast<int>(i);
      if (scene.objects[i].fixed || still_supported(scene, ii)) continue;
      drop(scene, ii);
      changed = true;
    }
    if (!changed) break;
  }
}

void put_back_strays(Scene& scene, Rng& rng, std::vector<int>* reset) {
  drop_unsupported(scene);
  if (scene.reset_policy == ResetPolicy::leave) return;
  const Eigen::Vector2f middle = 0.5f * (scene.workspace.min + scene.workspace.max);
  const float surface = fixed_surface_below(scene, middle, std::numeric_limits<float>::infinity());
  for (int pass = 0; pass < 3; ++pass) {
    bool changed = false;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const int ii = static_cast<int>(i);
      SceneObject& object = scene.objects[i];
      if (object.fixed) continue;
      const bool fell = object.world_box().min().z() < surface - 0.05f;
      // Pressed against a fixed object standing on the table (the panel,
      // the screen): the push that left it there could not move it again.
      const bool pinned = blocked(scene, {ii}, kPinnedMargin);
      if (!fell && !pinned && scene.workspace.contains(centre_xy(object))) continue;
      for (const int r : scene.riders(ii)) scene.objects[r].support = -1;
      if (put_back(scene, ii, surface, rng) && !contains(*reset, ii)) reset->push_back(ii);
      changed = true;
    }
    drop_unsupported(scene);
    if (!changed) break;
  }
}

}  // namespace affmap::robot::sim::internal
