#include "robot/sim/physics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Geometry>

#include "robot/sim/internal/motion.h"

namespace affmap::robot::sim {
namespace {

constexpr float kDegree = 3.14159265f / 180.0f;

Eigen::Vector3f lift3(const Eigen::Vector2f& v, float z = 0.0f) { return {v.x(), v.y(), z}; }

/// The cap's pressing axis in the world: a cylinder's axis, a box's thinnest axis.
Eigen::Vector3f cap_axis(const SceneObject& object, std::size_t part) {
  const Part& p = object.parts[part];
  Eigen::Vector3f::Index axis = 2;
  if (p.shape.kind() == ShapeKind::box) p.shape.half_extents().minCoeff(&axis);
  return object.part_pose(part).linear().col(axis);
}

/// What the fingers close on: the narrowest side of the object's box among
/// its (nearly) horizontal axes — the wrist turns to grasp across it.
double grasp_width(const SceneObject& object) {
  if (object.fixed) {
    const Eigen::Vector3f size = object.world_box().sizes();
    return std::min(size.x(), size.y());
  }
  const Eigen::Vector3f size = object.local_box().sizes();
  double width = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(object.pose.linear().col(k).z()) < 0.7f) width = std::min<double>(width, size[k]);
  }
  return width;
}

bool same_pose(const Eigen::Isometry3f& a, const Eigen::Isometry3f& b) {
  return (a.translation() - b.translation()).norm() < 5e-4f &&
         (a.linear() - b.linear()).cwiseAbs().maxCoeff() < 1e-3f;
}

}  // namespace

bool push_is_on_top(const Eigen::Vector3f& normal) { return std::abs(normal.z()) > 0.7f; }

Eigen::Vector2f push_stroke_direction(const Eigen::Vector3f& target, const Eigen::Vector3f& normal) {
  const Eigen::Vector2f into(-normal.x(), -normal.y());
  if (into.norm() > 0.3f) return into.normalized();
  const Eigen::Vector2f away = target.head<2>();
  return away.norm() > 1e-6f ? Eigen::Vector2f(away.normalized()) : Eigen::Vector2f::UnitX();
}

std::string to_string(core::Primitive primitive, const Effect& effect) {
  const core::Outcome& o = effect.outcome;
  std::string text = std::string(core::to_string(primitive)) + " " + std::string(core::to_string(o.status));
  if (o.status == core::OutcomeStatus::unreachable) return text + ": " + o.reason;
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, " by the %s arm in %.1f s", std::string(core::to_string(o.arm)).c_str(),
                o.duration);
  text += buffer;
  if (!o.reason.empty()) text += " (" + o.reason + ")";
  if (o.gripper_opening) {
    std::snprintf(buffer, sizeof buffer, "; gripper opening %.3f m", *o.gripper_opening);
    text += buffer;
  }
  text += effect.contact.empty() ? "; touched nothing" : "; touched " + effect.contact;
  if (effect.pressed) text += "; a button was pressed";
  for (std::size_t i = 0; i < effect.moved.size(); ++i) {
    const Eigen::Vector3f& d = effect.moved_by[i];
    std::snprintf(buffer, sizeof buffer, " by (%+.3f, %+.3f, %+.3f) m", d.x(), d.y(), d.z());
    text += (i == 0 ? "; moved " : ", ") + effect.moved[i] + buffer;
  }
  for (std::size_t i = 0; i < effect.reset.size(); ++i) text += (i == 0 ? "; put back " : ", ") + effect.reset[i];
  return text;
}

Physics::Physics(const PhysicsOptions& options) : options_(options), arms_(options) {
  options_.validate();
}

bool Physics::plan(Effect& effect, core::Arm arm, const Eigen::Vector3f& target,
                   const std::vector<Eigen::Vector3f>& waypoints) const {
  const ArmChoice choice = arms_.choose(arm, target, waypoints);
  if (!choice.reachable()) {
    effect.outcome.status = core::OutcomeStatus::unreachable;
    effect.outcome.reason = choice.reason;
    return false;
  }
  effect.outcome.arm = choice.arm;
  const Eigen::Vector3f home = arms_.shoulder(choice.arm) + Eigen::Vector3f(0.25f, 0.0f, -0.25f);
  double path = (waypoints.front() - home).norm() + (waypoints.back() - home).norm();
  for (std::size_t k = 1; k < waypoints.size(); ++k) path += (waypoints[k] - waypoints[k - 1]).norm();
  effect.outcome.duration = options_.overhead_seconds + path / options_.arm_speed;
  return true;
}

Effect Physics::apply(Scene& scene, core::Primitive primitive, const Eigen::Vector3f& target,
                      const Eigen::Vector3f& normal, core::Arm arm, double time,
                      internal::Rng& rng) const {
  std::vector<Eigen::Isometry3f> before;
  for (const SceneObject& object : scene.objects) before.push_back(object.pose);
  const Eigen::Vector3f n = normal.norm() > 1e-6f ? Eigen::Vector3f(normal.normalized())
                                                  : Eigen::Vector3f::UnitZ();
  Effect effect;
  switch (primitive) {
    case core::Primitive::push: effect = push(scene, target, n, arm, rng); break;
    case core::Primitive::press: effect = press(scene, target, n, arm, time, rng); break;
    case core::Primitive::lift: effect = lift(scene, target, arm, rng); break;
  }
  internal::drop_unsupported(scene);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (same_pose(before[i], scene.objects[i].pose)) continue;
    effect.moved.push_back(scene.objects[i].name);
    effect.moved_by.push_back(scene.objects[i].pose.translation() - before[i].translation());
  }
  return effect;
}

std::vector<std::string> Physics::reset(Scene& scene, internal::Rng& rng) const {
  std::vector<int> reset;
  internal::put_back_strays(scene, rng, &reset);
  std::vector<std::string> names;
  for (const int r : reset) names.push_back(scene.objects[r].name);
  return names;
}

void Physics::shove(Scene& scene, int i, const Eigen::Vector3f& contact, const Eigen::Vector2f& d,
                    float distance, internal::Rng& rng) const {
  if (distance <= 0.0f) return;
  const SceneObject& object = scene.objects[i];
  const Eigen::AlignedBox3f box = object.world_box();
  const float height = box.sizes().z();
  const float r = std::max(internal::footprint_radius(object), 0.005f);
  const float depth_along = box.sizes().head<2>().dot(d.cwiseAbs());
  if (height > 1.5f * depth_along && contact.z() - box.min().z() > 0.6f * height) {
    internal::topple(scene, i, d);
    return;
  }
  const Eigen::Vector2f offset = contact.head<2>() - box.center().head<2>();
  const float lateral = d.x() * offset.y() - d.y() * offset.x();
  float yaw = -static_cast<float>(options_.turn_gain) * (lateral / r) * (distance / r);
  yaw = std::clamp(yaw, -45.0f * kDegree, 45.0f * kDegree) +
        static_cast<float>(rng.normal() * options_.push_yaw_scatter_deg) * kDegree;
  const Eigen::Vector2f side(-d.y(), d.x());
  const Eigen::Vector2f delta = d * distance + side * static_cast<float>(rng.normal() * options_.push_scatter);
  internal::slide(scene, i, delta, yaw);
}

Effect Physics::push(Scene& scene, const Eigen::Vector3f& target, const Eigen::Vector3f& normal,
                     core::Arm arm, internal::Rng& rng) const {
  Effect effect;
  const Eigen::Vector2f d = push_stroke_direction(target, normal);
  const auto tip = static_cast<float>(options_.tip_radius);
  float z = push_is_on_top(normal) ? target.z() - static_cast<float>(options_.push_depth) : target.z();
  z = std::max(z, internal::fixed_surface_below(scene, target.head<2>(), target.z()) + tip + 0.002f);
  const Eigen::Vector3f through(target.x(), target.y(), z);
  const Eigen::Vector3f a = through - lift3(d) * static_cast<float>(options_.approach_distance);
  const Eigen::Vector3f above = a + Eigen::Vector3f(0.0f, 0.0f, 0.05f);
  // A stroke whose end is out of reach is shortened to what the arm reaches,
  // in quarters of push_travel, never short of the target.
  Eigen::Vector3f b = through;
  for (int quarter = 4; quarter >= 0; --quarter) {
    b = through + lift3(d) * static_cast<float>(options_.push_travel * quarter / 4.0);
    if (quarter == 0 || arms_.choose(arm, target, {above, a, through, b}).reachable()) break;
  }
  if (!plan(effect, arm, target, {above, a, through, b})) return effect;
  const internal::Contact contact = internal::sweep(scene, a, b, tip);
  if (contact.object < 0) return effect;
  effect.contact = scene.objects[contact.object].name;
  if (scene.objects[contact.object].fixed) return effect;  // the hand is stopped
  shove(scene, contact.object, contact.point, d, (b - a).norm() - contact.distance, rng);
  return effect;
}

Effect Physics::press(Scene& scene, const Eigen::Vector3f& target, const Eigen::Vector3f& normal,
                      core::Arm arm, double time, internal::Rng& rng) const {
  Effect effect;
  // Only two orientations: straight down, or horizontal into the surface.
  const bool vertical = std::abs(normal.z()) >= 0.7071f;
  const Eigen::Vector3f d = vertical ? Eigen::Vector3f(0.0f, 0.0f, -1.0f)
                                     : lift3(push_stroke_direction(target, normal));
  const auto tip = static_cast<float>(options_.tip_radius);
  const Eigen::Vector3f a = target - d * static_cast<float>(options_.approach_distance);
  const Eigen::Vector3f b = target + d * static_cast<float>(options_.press_depth);
  if (!plan(effect, arm, target, {a, target, b})) return effect;
  const internal::Contact contact = internal::sweep(scene, a, b, tip);
  if (contact.object < 0) return effect;
  const SceneObject& object = scene.objects[contact.object];
  effect.contact = object.name;
  const float remaining = (b - a).norm() - contact.distance;
  if (object.parts[contact.part].role == PartRole::cap) {
    const float along = std::abs(cap_axis(object, contact.part).dot(d));
    if (along >= std::cos(static_cast<float>(options_.press_angle_tolerance_deg) * kDegree) &&
        remaining >= options_.press_activation) {
      effect.pressed = true;
      const Eigen::Vector3f home =
          arms_.shoulder(effect.outcome.arm) + Eigen::Vector3f(0.25f, 0.0f, -0.25f);
      const double at = time + 0.5 * options_.overhead_seconds +
                        ((a - home).norm() + contact.distance) / options_.arm_speed;
      scene.screen_active_until = at + scene.screen.active_seconds;
    }
  }
  if (!object.fixed && !vertical) {
    shove(scene, contact.object, contact.point, d.head<2>().normalized(), remaining, rng);
  }
  return effect;
}

Effect Physics::lift(Scene& scene, const Eigen::Vector3f& target, core::Arm arm,
                     internal::Rng& rng) const {
  Effect effect;
  const float floor = internal::fixed_surface_below(scene, target.head<2>(), target.z());
  const float grasp_z = std::max(target.z() - static_cast<float>(options_.grasp_depth), floor + 0.005f);
  const Eigen::Vector3f grasp(target.x(), target.y(), grasp_z);
  const Eigen::Vector3f above = target + Eigen::Vector3f(0.0f, 0.0f, static_cast<float>(options_.lift_height));
  if (!plan(effect, arm, target, {above, grasp, above})) return effect;
  effect.outcome.gripper_opening = 0.0;
  int held = -1;
  float best = 0.01f;  // the fingers close on what is within 1 cm of the grasp point
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    std::size_t part = 0;
    const float dist = scene.objects[j].signed_distance(grasp, &part);
    if (dist < best) best = dist, held = static_cast<int>(j);
  }
  if (held < 0) return effect;  // closed on air
  SceneObject& object = scene.objects[held];
  effect.contact = object.name;
  const double width = grasp_width(object);
  if (width > options_.gripper_max_opening - 0.002) return effect;  // fingers land on top of it
  if (object.fixed) {
    effect.outcome.status = core::OutcomeStatus::failed;
    effect.outcome.reason = "the arm could not rise: \"" + object.name + "\" is fixed to the scene";
    effect.outcome.gripper_opening = width;
    return effect;
  }
  if (!object.liftable) return effect;  // it slips out of the fingers: closed
  effect.outcome.gripper_opening = width;
  // Up (what rested on it falls), then released: it lands near where it was.
  const Eigen::Isometry3f start = object.pose;
  object.pose.translation().z() += 10.0f;
  internal::drop_unsupported(scene);
  const Eigen::Vector3f centre = start.translation();
  const float yaw = static_cast<float>(rng.normal() * options_.release_yaw_deg) * kDegree;
  const Eigen::Vector3f shift(static_cast<float>(rng.normal() * options_.release_scatter),
                              static_cast<float>(rng.normal() * options_.release_scatter), 0.01f);
  object.pose = Eigen::Translation3f(centre + shift) * Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()) *
                Eigen::Translation3f(-centre) * start;
  object.support = -1;
  return effect;
}

}  // namespace affmap::robot::sim
