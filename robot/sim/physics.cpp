#include "robot/sim/physics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include <Eigen/Geometry>

#include "robot/sim/internal/placement.h"
#include "robot/sim/mjcf.h"

namespace affmap::robot::sim {
namespace {

/// The arm's controller gives up on a motion when the end effector lags its
/// target by more than this for this long (something stops it).
constexpr double kStallLag = 0.02;
constexpr double kStallSeconds = 0.25;
/// An object pressed this close to a fixed one is put back (no later push
/// could move it there). Metres.
constexpr float kPinnedMargin = 0.006f;
/// An object none of whose box corners moved this far did not move (soft
/// contacts let resting objects tremble by a fraction of a millimetre). Metres.
constexpr double kStill = 1e-3;
/// A lift whose gripper stayed this far below its lift height did not lift
/// what it held (the gripper detector's default `max_shortfall`). Metres.
constexpr double kStalledBelow = 0.02;
/// Fingers open less than this at the top hold nothing (the gripper
/// detector's default `closed_opening`). Metres.
constexpr double kShut = 0.005;

Eigen::Vector3d d3(const Eigen::Vector3f& v) { return v.cast<double>(); }
Eigen::Vector3f lift3(const Eigen::Vector2f& v, float z = 0.0f) { return {v.x(), v.y(), z}; }

/// Moves one end effector along polylines at the arm's speed, one physics
/// step at a time, calling `watch` after each (it may end the motion).
class Follower {
 public:
  Follower(World& world, Effector effector, double speed, double yaw)
      : world_(world), effector_(effector), speed_(speed), yaw_(yaw) {}

  /// Follows `path` from its first point (where the servo's target is).
  /// Returns false when the effector stalled; it then stays where it was
  /// stopped, its servo holding it there.
  bool go(const std::vector<Eigen::Vector3d>& path, const std::function<bool()>& watch = {}) {
    const double dt = world_.options().timestep;
    if (!path.empty()) last_ = path.front();
    double lagging = 0.0;
    for (std::size_t k = 1; k < path.size(); ++k) {
      const Eigen::Vector3d segment = path[k] - path[k - 1];
      const int steps = std::max(1, static_cast<int>(std::ceil(segment.norm() / (speed_ * dt))));
      for (int s = 1; s <= steps; ++s) {
        const Eigen::Vector3d target = path[k - 1] + segment * (static_cast<double>(s) / steps);
        world_.command(effector_, target, yaw_);
        last_ = target;
        world_.step();
        elapsed_ += dt;
        if (watch && watch()) return true;
        lagging = (target - world_.position(effector_)).norm() > kStallLag ? lagging + dt : 0.0;
        if (lagging >= kStallSeconds) {
          last_ = world_.position(effector_);
          world_.command(effector_, last_, yaw_);
          return false;
        }
      }
    }
    return true;
  }

  void hold(double seconds, const std::function<bool()>& watch = {}) {
    const double dt = world_.options().timestep;
    for (double t = 0.0; t < seconds; t += dt) {
      world_.step();
      elapsed_ += dt;
      if (watch && watch()) return;
    }
  }

  /// Waits until the effector is within 2 mm of where it was sent, or has
  /// stopped short of it (held back by something), for at most 0.5 s.
  void catch_up(const std::function<bool()>& watch = {}) {
    const double dt = world_.options().timestep;
    Eigen::Vector3d was = world_.position(effector_);
    for (double t = 0.0; t < 0.5; t += dt) {
      world_.step();
      elapsed_ += dt;
      if (watch && watch()) return;
      const Eigen::Vector3d now = world_.position(effector_);
      if ((now - last_).norm() < 0.002 || ((now - was).norm() < 1e-5 && t > 0.05)) return;
      was = now;
    }
  }

  /// Simulated seconds of motion so far.
  double elapsed() const { return elapsed_; }
  /// Where the servo was last sent.
  const Eigen::Vector3d& last_target() const { return last_; }
  void set_speed(double speed) { speed_ = speed; }

 private:
  World& world_;
  Effector effector_;
  double speed_, yaw_;
  double elapsed_ = 0.0;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
};

/// Brings an effector to `start` the way an arm does: from above, down the
/// vertical through it, starting clear of whatever stands there (what is
/// under the path is met on the way). `reach`: how far its geometry extends
/// sideways from its origin.
void arrive(World& world, const Scene& scene, Follower& motion, Effector effector, const Eigen::Vector3d& start,
            double reach, double yaw, double opening, const std::function<bool()>& watch = {}) {
  const float top = internal::highest_top(scene, start.head<2>().cast<float>(), static_cast<float>(reach));
  const double clear = std::max(start.z(), static_cast<double>(top) + 0.02);
  const Eigen::Vector3d above(start.x(), start.y(), clear);
  world.put(effector, above, yaw, opening);
  if (clear > start.z()) {
    motion.go({above, start}, watch);
  } else {
    motion.go({start}, watch);  // there already
  }
}

/// The box (world) around a path, grown by `margin`.
Eigen::AlignedBox3d around(const std::vector<Eigen::Vector3d>& path, double margin) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : path) box.extend(p);
  box.min().array() -= margin;
  box.max().array() += margin;
  return box;
}

/// Remembers the first object an effector touches.
std::function<bool()> first_contact(World& world, Effector effector, const Scene& scene, std::string& contact) {
  return [&world, effector, &scene, &contact] {
    if (contact.empty()) {
      const std::vector<int> touched = world.touching(effector);
      if (!touched.empty()) contact = scene.objects[static_cast<std::size_t>(touched.front())].name;
    }
    return false;
  };
}

/// The largest displacement of a corner of the object's box between poses.
double largest_move(const SceneObject& object, const Eigen::Isometry3d& from, const Eigen::Isometry3d& to) {
  const Eigen::AlignedBox3f box = object.local_box();
  double largest = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d c = box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(corner)).cast<double>();
    largest = std::max(largest, (to * c - from * c).norm());
  }
  return largest;
}

/// How far the object moved as the camera would see it: for one that is
/// round about its vertical axis, the largest displacement of the ends of
/// that axis (a bowl or a can spun in place has not visibly moved); for
/// others, of the corners of its box.
double visible_move(const SceneObject& object, bool round, const Eigen::Isometry3d& from,
                    const Eigen::Isometry3d& to) {
  if (!round) return largest_move(object, from, to);
  const Eigen::AlignedBox3f box = object.local_box();
  double largest = 0.0;
  for (const float z : {box.min().z(), box.max().z()}) {
    const Eigen::Vector3d end(0.0, 0.0, z);
    largest = std::max(largest, (to * end - from * end).norm());
  }
  return largest;
}

struct PushPath {
  Eigen::Vector2f direction;
  std::vector<Eigen::Vector3f> points;  // above the approach, approach, through the target, stroke end
};

/// The push's path at `target` with a stroke of `travel` past it.
PushPath push_path(const Scene& scene, const PhysicsOptions& o, const Eigen::Vector3f& target,
                   const Eigen::Vector3f& normal, double travel) {
  PushPath path;
  path.direction = push_stroke_direction(target, normal);
  const Eigen::Vector3f d = lift3(path.direction);
  const auto tip = static_cast<float>(o.tip_radius);
  float z = push_is_on_top(normal) ? target.z() - static_cast<float>(o.push_depth) : target.z();
  z = std::max(z, internal::fixed_surface_below(scene, target.head<2>(), target.z()) + tip + 0.002f);
  const Eigen::Vector3f through(target.x(), target.y(), z);
  const Eigen::Vector3f a = through - d * static_cast<float>(o.approach_distance);
  path.points = {a + Eigen::Vector3f(0.0f, 0.0f, 0.05f), a, through, through + d * static_cast<float>(travel)};
  return path;
}

/// The grasp a lift makes at `target`: where the gripper closes (between
/// its fingertips) and how it is turned (yaw of its closing axis + 90°).
struct Grasp {
  Eigen::Vector3f point;
  double yaw = 0.0;
};

Grasp plan_grasp(const Scene& scene, const PhysicsOptions& o, const Eigen::Vector3f& target) {
  const float floor = internal::fixed_surface_below(scene, target.head<2>(), target.z());
  Grasp grasp;
  grasp.point = Eigen::Vector3f(target.x(), target.y(),
                                std::max(target.z() - static_cast<float>(o.grasp_depth), floor + 0.005f));
  // What lies under the target: the part nearest the grasp point, within 1 cm.
  int held = -1;
  float best = 0.01f;
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    const float dist = scene.objects[j].signed_distance(grasp.point);
    if (dist < best) best = dist, held = static_cast<int>(j);
  }
  if (held < 0) return grasp;
  const SceneObject& object = scene.objects[static_cast<std::size_t>(held)];
  // The closing axis: the narrowest (nearly) horizontal axis of its box.
  Eigen::Vector2f axis = Eigen::Vector2f::UnitX();
  float width = std::numeric_limits<float>::infinity();
  Eigen::Vector2f centre;
  if (object.fixed) {
    const Eigen::AlignedBox3f box = object.world_box();
    centre = box.center().head<2>();
    if (box.sizes().x() <= box.sizes().y()) width = box.sizes().x(), axis = Eigen::Vector2f::UnitX();
    else width = box.sizes().y(), axis = Eigen::Vector2f::UnitY();
  } else {
    const Eigen::AlignedBox3f local = object.local_box();
    centre = (object.pose * local.center()).head<2>();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f column = object.pose.linear().col(k);
      if (std::abs(column.z()) >= 0.7f || local.sizes()[k] >= width) continue;
      width = local.sizes()[k];
      axis = column.head<2>().normalized();
    }
  }
  grasp.yaw = std::atan2(-axis.x(), axis.y());  // the gripper's local y along the axis
  if (width < o.gripper_max_opening) {
    // Centred across it, as a grasp planner centres the fingers.
    const Eigen::Vector2f xy = grasp.point.head<2>();
    grasp.point.head<2>() = xy - axis * (xy - centre).dot(axis);
  }
  return grasp;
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
  if (o.shortfall && *o.shortfall > kStalledBelow) {
    std::snprintf(buffer, sizeof buffer, "; stalled %.0f cm short", 100.0 * *o.shortfall);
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

Physics::Physics(const PhysicsOptions& options) : options_(options), arms_(options) { options_.validate(); }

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

Effect Physics::apply(World& world, Scene& scene, core::Primitive primitive, const Eigen::Vector3f& target,
                      const Eigen::Vector3f& normal, core::Arm arm, double time, internal::Rng& rng) const {
  std::vector<Eigen::Isometry3d> before;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) before.push_back(world.pose(i));
  const Eigen::Vector3f n = normal.norm() > 1e-6f ? Eigen::Vector3f(normal.normalized()) : Eigen::Vector3f::UnitZ();
  Effect effect;
  switch (primitive) {
    case core::Primitive::push: effect = push(world, scene, target, n, arm, &rng); break;
    case core::Primitive::press: effect = press(world, scene, target, n, arm, time); break;
    case core::Primitive::lift: effect = lift(world, scene, target, arm); break;
  }
  world.wake_all();
  world.write_poses(scene);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const Eigen::Isometry3d after = world.pose(i);
    if (scene.objects[i].fixed || largest_move(scene.objects[i], before[i], after) < kStill) continue;
    effect.moved.push_back(scene.objects[i].name);
    effect.moved_by.push_back((after.translation() - before[i].translation()).cast<float>());
  }
  return effect;
}

Effect Physics::push(World& world, const Scene& scene, const Eigen::Vector3f& target, const Eigen::Vector3f& normal,
                     core::Arm arm, internal::Rng* rng) const {
  Effect effect;
  // A stroke whose end is out of reach is shortened to what the arm reaches,
  // in quarters of push_travel, never short of the target.
  PushPath path;
  for (int quarter = 4; quarter >= 0; --quarter) {
    path = push_path(scene, options_, target, normal, options_.push_travel * quarter / 4.0);
    if (quarter == 0 || arms_.choose(arm, target, path.points).reachable()) break;
  }
  if (!plan(effect, arm, target, path.points)) return effect;
  // The arm's execution error: the whole path a little to one side.
  const Eigen::Vector3f side(-path.direction.y(), path.direction.x(), 0.0f);
  const auto offset = side * static_cast<float>(rng->normal() * options_.push_scatter);
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3f& p : path.points) points.push_back(d3(p + offset));
  world.sleep_outside(around(points, options_.tip_radius));
  Follower arm_motion(world, Effector::pusher, options_.arm_speed, 0.0);
  const auto watch = first_contact(world, Effector::pusher, scene, effect.contact);
  arrive(world, scene, arm_motion, Effector::pusher, points.front(), options_.tip_radius, 0.0, 0.0, watch);
  arm_motion.go(points, watch);
  // Away from what it pushed, then up (rising while pressed against a face
  // would drag it along).
  const Eigen::Vector3d stopped = arm_motion.last_target();
  const Eigen::Vector3d back = stopped - d3(lift3(path.direction)) * 0.03;
  arm_motion.go({stopped, back, back + Eigen::Vector3d(0.0, 0.0, 0.1)}, watch);
  world.park(Effector::pusher);
  world.settle(options_.settle_seconds);
  return effect;
}

double Physics::push_displacement(World& world, const Scene& scene, const Eigen::Vector3f& target,
                                  const Eigen::Vector3f& normal, std::size_t watch, double enough) const {
  // The stroke push() makes there: shortened to what the arm reaches; a
  // target no arm reaches at all is pushed with the whole stroke (what the
  // object would do says nothing about the arm).
  double travel = options_.push_travel;
  for (int quarter = 4; quarter >= 0; --quarter) {
    const double t = options_.push_travel * quarter / 4.0;
    if (arms_.choose(core::Arm::automatic, target, push_path(scene, options_, target, normal, t).points).reachable()) {
      travel = t;
      break;
    }
  }
  const PushPath path = push_path(scene, options_, target, normal, travel);
  const Eigen::Vector3d d = d3(lift3(path.direction));
  const Eigen::Vector3d a = d3(path.points[1]), through = d3(path.points[2]);
  const SceneObject& object = scene.objects[watch];
  const bool round = object.round_about_vertical();
  const Eigen::Isometry3d start = world.pose(watch);
  double moved = 0.0;
  world.sleep_outside(around({a, d3(path.points[3])}, options_.tip_radius));
  Follower arm_motion(world, Effector::pusher, options_.arm_speed, 0.0);
  const auto far_enough = [&] {
    moved = visible_move(object, round, start, world.pose(watch));
    return moved >= enough;
  };
  // The same stroke as push(), from the approach pose (the descent to it
  // meets what the stroke would), faster through free space: until the
  // fingertip touches something it moves at four times the arm's speed, as
  // nothing it could meet there depends on how fast it went.
  arrive(world, scene, arm_motion, Effector::pusher, a, options_.tip_radius, 0.0, 0.0, far_enough);
  if (moved >= enough) return moved;
  arm_motion.set_speed(4.0 * options_.arm_speed);
  const Eigen::Vector3d near = through - d * (options_.tip_radius + 0.02);
  if ((near - a).dot(d) > 0.0) {
    arm_motion.go({a, near}, [&] { return far_enough() || !world.touching(Effector::pusher).empty(); });
    if (moved >= enough) return moved;
  }
  // Then at the arm's speed through the target: an object the push moves
  // goes along from the first centimetres on; one that has not moved 2 cm
  // when the fingertip is 4 cm past the target is held by something (or the
  // fingertip slid off it).
  arm_motion.set_speed(options_.arm_speed);
  if (arm_motion.go({arm_motion.last_target(), through + d * std::min(0.04, travel)}, far_enough) && moved < enough) {
    arm_motion.hold(0.1, far_enough);
  }
  return moved;
}

namespace {

/// A press's line: straight down onto a top, or horizontal into a face
/// (only these two orientations), from the approach point `a` through the
/// target to `b`, press_depth beyond it.
struct PressLine {
  bool vertical = true;
  Eigen::Vector3f d, a, b;
};

PressLine press_line(const Eigen::Vector3f& target, const Eigen::Vector3f& normal, const PhysicsOptions& o) {
  PressLine line;
  line.vertical = std::abs(normal.z()) >= 0.7071f;
  line.d = line.vertical ? Eigen::Vector3f(0.0f, 0.0f, -1.0f) : lift3(push_stroke_direction(target, normal));
  line.a = target - line.d * static_cast<float>(o.approach_distance);
  line.b = target + line.d * static_cast<float>(o.press_depth);
  return line;
}

}  // namespace

double Physics::press_stroke(World& world, const Scene& scene, const Eigen::Vector3f& target,
                             const Eigen::Vector3f& normal, std::string& contact, bool until_switched) const {
  const PressLine line = press_line(target, normal, options_);
  // The finger points back along the press: down onto a top, and into a
  // panel's face as a gripper held level (not a finger hanging down, whose
  // shaft would press whatever is above the target); up again afterwards.
  const Eigen::Vector3d back = -line.d.cast<double>().normalized();
  const Eigen::Vector3d along = line.vertical ? Eigen::Vector3d::UnitZ() : back;
  world.point_finger(along);
  struct Upright {
    World& world;
    ~Upright() { world.point_finger(Eigen::Vector3d::UnitZ()); }
  } upright{world};
  const Eigen::Vector3d a = d3(line.a), b = d3(line.b);
  world.sleep_outside(around({a, b, a + kPusherLength * along}, options_.tip_radius));
  Follower arm_motion(world, Effector::pusher, options_.arm_speed, 0.0);
  const auto touched = first_contact(world, Effector::pusher, scene, contact);
  double switched = -1.0;
  const auto watch = [&] {
    touched();
    if (switched < 0.0 && world.deepest_cap_travel() >= options_.press_activation) switched = arm_motion.elapsed();
    return until_switched && switched >= 0.0;
  };
  // Lowered to the approach point clear of what lies under the level finger.
  const double reach = options_.tip_radius + (line.vertical ? 0.0 : kPusherLength);
  arrive(world, scene, arm_motion, Effector::pusher, a, reach, 0.0, 0.0, watch);
  if (until_switched && switched >= 0.0) return switched;
  arm_motion.go({a, b}, watch);
  if (until_switched && switched >= 0.0) return switched;
  arm_motion.hold(0.2, watch);
  if (until_switched) return switched;
  const Eigen::Vector3d stopped = world.position(Effector::pusher);
  arm_motion.go({stopped, a}, watch);
  world.park(Effector::pusher);
  world.settle(options_.settle_seconds);
  return switched;
}

Effect Physics::press(World& world, Scene& scene, const Eigen::Vector3f& target, const Eigen::Vector3f& normal,
                      core::Arm arm, double time) const {
  Effect effect;
  const PressLine line = press_line(target, normal, options_);
  if (!plan(effect, arm, target, {line.a, target, line.b})) return effect;
  const double switched = press_stroke(world, scene, target, normal, effect.contact, false);
  if (switched >= 0.0) {
    effect.pressed = true;
    const Eigen::Vector3f home = arms_.shoulder(effect.outcome.arm) + Eigen::Vector3f(0.25f, 0.0f, -0.25f);
    const double at = time + 0.5 * options_.overhead_seconds + (line.a - home).norm() / options_.arm_speed + switched;
    scene.screen_active_until = at + scene.screen.active_seconds;
  }
  return effect;
}

bool Physics::press_activates(World& world, const Scene& scene, const Eigen::Vector3f& target,
                              const Eigen::Vector3f& normal) const {
  std::string contact;
  const Eigen::Vector3f n = normal.norm() > 1e-6f ? Eigen::Vector3f(normal.normalized()) : Eigen::Vector3f::UnitZ();
  return press_stroke(world, scene, target, n, contact, true) >= 0.0;
}

namespace {

/// What the lift's grasp did: the fingers' opening at the top, how far below
/// the top the gripper stayed, and where the fingers closed.
struct Raise {
  double opening = 0.0;
  double short_by = 0.0;
  Eigen::Vector3d closed = Eigen::Vector3d::Zero();
};

/// Down open to the grasp, close until the fingers stop, up by the lift
/// height, hold there. `quick` (the ground truth): the way down at four
/// times the arm's speed through the free space above everything that
/// stands under the gripper, and at the arm's speed from 2 cm above it on,
/// so that what the fingers meet they meet as fast as the robot's do (a
/// stack of mugs struck faster topples differently); and no rise when the
/// fingers closed on nothing (they read shut at the top too).
Raise grasp_and_raise(World& world, const Scene& scene, const PhysicsOptions& o, const Grasp& grasp, bool quick,
                      const std::function<bool()>& watch) {
  const Eigen::Vector3d g = d3(grasp.point);
  const Eigen::Vector3d above = g + Eigen::Vector3d(0.0, 0.0, o.lift_height);
  const double reach = 0.5 * o.gripper_max_opening + kFingerThickness + 0.01;
  Follower arm_motion(world, Effector::gripper, o.arm_speed, grasp.yaw);
  arrive(world, scene, arm_motion, Effector::gripper, above, reach, grasp.yaw, o.gripper_max_opening, watch);
  std::vector<Eigen::Vector3d> down{above, g};
  if (quick) {
    const double top = internal::highest_top(scene, grasp.point.head<2>(), static_cast<float>(reach));
    const Eigen::Vector3d near(g.x(), g.y(), std::max(g.z(), top + 0.02));
    if (near.z() < above.z()) {
      arm_motion.set_speed(4.0 * o.arm_speed);
      arm_motion.go({above, near});
      arm_motion.set_speed(o.arm_speed);
      down = {near, g};
    }
  }
  arm_motion.go(down, watch);
  // The controller lets the hand get there (or stop against something),
  // then closes until the fingers stop (on the object, or shut).
  arm_motion.catch_up(watch);
  world.command_fingers(0.0);
  double last = world.opening(), still = 0.0;
  arm_motion.hold(0.5, [&] {
    if (watch) watch();
    // Stopped: slower than 2 cm/s for 50 ms (pads on an object tremble).
    still = std::abs(world.opening() - last) < 0.02 * o.timestep ? still + o.timestep : 0.0;
    last = world.opening();
    return still >= 0.05;
  });
  Raise raise;
  raise.closed = world.position(Effector::gripper);
  if (quick && world.opening() < kShut) return raise;
  const Eigen::Vector3d top = raise.closed + Eigen::Vector3d(0.0, 0.0, o.lift_height);
  arm_motion.go({raise.closed, top}, watch);
  arm_motion.hold(0.3, watch);
  // Pads closed on each other interpenetrate by a few micrometres in the
  // contact solver: what the gripper's encoder would read is 0, not the
  // slightly negative sum of the two slides.
  raise.opening = std::max(0.0, world.opening());
  raise.short_by = top.z() - world.position(Effector::gripper).z();
  return raise;
}

}  // namespace

Effect Physics::lift(World& world, const Scene& scene, const Eigen::Vector3f& target, core::Arm arm) const {
  Effect effect;
  const Grasp grasp = plan_grasp(scene, options_, target);
  const Eigen::Vector3d g = d3(grasp.point);
  const Eigen::Vector3d above = g + Eigen::Vector3d(0.0, 0.0, options_.lift_height);
  if (!plan(effect, arm, target, {above.cast<float>(), grasp.point, above.cast<float>()})) return effect;
  world.sleep_outside(around({above, g}, 0.5 * options_.gripper_max_opening + 0.02));
  const auto watch = first_contact(world, Effector::gripper, scene, effect.contact);
  const Raise raise = grasp_and_raise(world, scene, options_, grasp, false, watch);
  effect.outcome.gripper_opening = raise.opening;
  // The arm's joints say how high the hand got: a lift that stalled under
  // its load ran to its end, and what it held did not rise.
  effect.outcome.shortfall = std::max(0.0, raise.short_by);
  // Put it back down where it was taken, and let go.
  Follower arm_motion(world, Effector::gripper, options_.arm_speed, grasp.yaw);
  const Eigen::Vector3d now = world.position(Effector::gripper);
  arm_motion.go({now, raise.closed + Eigen::Vector3d(0.0, 0.0, 0.01)}, watch);
  world.command_fingers(options_.gripper_max_opening);
  arm_motion.hold(0.3, watch);
  const Eigen::Vector3d released = world.position(Effector::gripper);
  arm_motion.go({released, released + Eigen::Vector3d(0.0, 0.0, options_.lift_height)}, watch);
  world.park(Effector::gripper);
  world.settle(options_.settle_seconds);
  return effect;
}

bool Physics::lift_holds(World& world, const Scene& scene, const Eigen::Vector3f& target) const {
  const Grasp grasp = plan_grasp(scene, options_, target);
  const Eigen::Vector3d g = d3(grasp.point);
  world.sleep_outside(around({g, g + Eigen::Vector3d(0.0, 0.0, options_.lift_height)},
                             0.5 * options_.gripper_max_opening + 0.02));
  // The robot's lift to its full height: a short rise told differently on
  // a bowl held by its rim, which slips out of the fingers higher up.
  const Raise raise = grasp_and_raise(world, scene, options_, grasp, true, {});
  return raise.opening > kShut && raise.short_by <= kStalledBelow;
}

std::vector<std::string> Physics::reset(World& world, Scene& scene, internal::Rng& rng,
                                        const std::vector<std::size_t>& put_back) const {
  std::vector<std::string> names;
  if (scene.reset_policy == ResetPolicy::leave) return names;
  const Eigen::Vector2f middle = 0.5f * (scene.workspace.min + scene.workspace.max);
  const float surface = internal::fixed_surface_below(scene, middle, std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    SceneObject& object = scene.objects[i];
    if (object.fixed) continue;
    const int ii = static_cast<int>(i);
    const Eigen::AlignedBox3f box = object.world_box();
    const bool fell = box.min().z() < surface - 0.05f;
    // Pressed against a fixed object standing on the table (the panel,
    // the screen): the push that left it there could not move it again.
    const bool pinned = internal::near_fixed(scene, ii, kPinnedMargin);
    const bool unstable = std::find(put_back.begin(), put_back.end(), i) != put_back.end();
    if (!fell && !pinned && !unstable && scene.workspace.contains(box.center().head<2>())) continue;
    const Eigen::Isometry3f was = object.pose;
    if (!internal::free_place(scene, ii, surface, kPinnedMargin, rng)) {
      object.pose = was;
      continue;
    }
    world.place(i, object.pose.cast<double>());
    names.push_back(object.name);
  }
  if (!names.empty()) {
    world.settle(options_.settle_seconds);
    world.write_poses(scene);
  }
  return names;
}

}  // namespace affmap::robot::sim
