#include "robot/sim/rollout_truth.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <limits>
#include <optional>
#include <utility>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "robot/sim/mjcf.h"

namespace affmap::robot::sim {

struct internal::TruthGroup {
  std::vector<std::size_t> members;
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal_sum = Eigen::Vector3f::Zero();
};

namespace {

constexpr float kBinRadians = 30.0f * 3.14159265f / 180.0f;
/// A group of fewer points borrows a neighbouring bin's answer when one is known.
constexpr std::size_t kFewPoints = 12;
/// What a push at an object's face can meet: along the stroke direction, its
/// approach (8 cm back, and the fingertip) and the first centimetres of its
/// stroke; sideways, the fingertip and a margin. Metres.
constexpr float kApproachReach = 0.10f;
constexpr float kStrokeReach = 0.05f;
constexpr float kSideMargin = 0.02f;
/// Points of a wide object within one cell of this size are decided by one
/// lift, or for each kind of face and stroke direction by one push. Metres.
constexpr float kCell = 0.03f;
/// A push question's cells are counted from the object's box, at most this
/// many along each axis (96 cm: a farther cell shares the last one's).
constexpr int kPushCellsPerAxis = 32;
/// The second member of a lift question's key on an object the gripper
/// closes across (no cell of a wider object lies this far away).
constexpr int kNarrowTop = std::numeric_limits<int>::min();
constexpr int kNarrowSide = std::numeric_limits<int>::min() + 1;
/// The second member of a lift_at() question's key.
constexpr int kLiftTarget = std::numeric_limits<int>::min() + 2;
/// push_at() keys add this to the top-face flag (0 or 1 for grouped pushes).
constexpr int kPushTarget = 2;
/// A target cell is counted from the object's box, at most this many along
/// each axis (1.28 m at 2 cm: a farther cell shares the last one's).
constexpr int kTargetCellsPerAxis = 64;
/// A rollout about an object simulates it and the movable objects within this
/// of it (and what touches those): what its push's approach and first
/// centimetres, or its lift's fingers, can meet. Metres.
constexpr float kLocalReach = 0.10f;
/// What a lift at an object can meet: its fingers' reach around it. Metres.
constexpr float kLiftNeighbourhood = 0.06f;
/// What a press at a cap can meet in front of it: the approach, the level
/// finger behind the fingertip and a margin. Metres.
constexpr float kPressReach = 0.20f;

/// Outward normal of the part at a world point on (or near) its surface.
Eigen::Vector3f world_normal(const SceneObject& object, std::size_t part, const Eigen::Vector3f& world) {
  const Eigen::Isometry3f pose = object.part_pose(part);
  return pose.linear() * object.parts[part].shape.normal_at(pose.inverse(Eigen::Isometry) * world);
}

using Group = internal::TruthGroup;

/// Where a lift's grasp on an object can differ: for an object the gripper
/// closes across (its narrowest nearly horizontal side is narrower than the
/// opening), the grasp planner centres the fingers across it, so only where
/// along its other horizontal side (`along`, a unit vector, from `centre`)
/// matters; on a wider one everything does (`along` empty).
struct LiftAxes {
  std::optional<Eigen::Vector3f> along;
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
};

LiftAxes lift_axes(const SceneObject& object, const PhysicsOptions& options) {
  const Eigen::AlignedBox3f local = object.local_box();
  int across = -1;
  float width = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(object.pose.linear().col(k).z()) >= 0.7f || local.sizes()[k] >= width) continue;
    width = local.sizes()[k];
    across = k;
  }
  LiftAxes axes;
  axes.centre = object.pose * local.center();
  if (across < 0 || width >= options.gripper_max_opening) return axes;
  for (int k = 0; k < 3; ++k) {
    if (k == across || std::abs(object.pose.linear().col(k).z()) >= 0.7f) continue;
    Eigen::Vector3f u = object.pose.linear().col(k);
    u.z() = 0.0f;
    axes.along = u.normalized();
  }
  if (!axes.along) axes.along = Eigen::Vector3f::UnitX();  // lying tipped over: any horizontal will do
  return axes;
}

/// Which cell of `size` of an object a point lies in, one int: the cell's
/// indices counted from the object's box corner, at most `per_axis` along
/// each axis (a farther cell shares the last one's).
int box_cell(const SceneObject& object, const Eigen::Vector3f& world, float size, int per_axis) {
  const Eigen::Vector3i c =
      ((world - object.world_box().min()) / size).array().floor().cast<int>().cwiseMax(0).cwiseMin(per_axis - 1);
  return c.x() + per_axis * (c.y() + per_axis * c.z());
}

/// Which 3 cm cell of a wide object a push question's point lies in.
int push_cell(const SceneObject& object, const Eigen::Vector3f& world) {
  return box_cell(object, world, kCell, kPushCellsPerAxis);
}

/// `v` made a unit vector, or up when it has no direction.
Eigen::Vector3f unit_or_up(const Eigen::Vector3f& v) {
  return v.norm() > 1e-6f ? Eigen::Vector3f(v.normalized()) : Eigen::Vector3f::UnitZ();
}

/// Which target cell of an object a target lies in (push_at, lift_at).
int target_cell(const SceneObject& object, const Eigen::Vector3f& world) {
  return box_cell(object, world, RolloutTruth::kTargetCell, kTargetCellsPerAxis);
}

/// The member of a group nearest to the group's mean (where its rollout aims).
std::size_t nearest_to_mean(const Group& g, const std::vector<SurfacePoint>& points) {
  const Eigen::Vector3f mean = g.sum / static_cast<float>(g.members.size());
  std::size_t nearest = g.members.front();
  float best = std::numeric_limits<float>::infinity();
  for (const std::size_t i : g.members) {
    const float d = (points[i].world - mean).squaredNorm();
    if (d < best) best = d, nearest = i;
  }
  return nearest;
}

/// Sets the truth of every member of the groups whose answer is yes: the
/// stale answer waiting for its turn, else the one known.
void mark(const std::map<std::tuple<int, int, int, int>, Group>& groups,
          const std::map<std::tuple<int, int, int, int>, bool>& waiting,
          const std::map<std::tuple<int, int, int, int>, bool>& known, std::vector<std::uint8_t>& truth) {
  for (const auto& [key, g] : groups) {
    const auto old = waiting.find(key);
    if (!(old != waiting.end() ? old->second : known.at(key))) continue;
    for (const std::size_t i : g.members) truth[i] = 1;
  }
}

/// Moved enough to change what a primitive does near it: a box corner went
/// 3 mm or more (a neighbour jostled by a millimetre changes nothing).
bool moved(const SceneObject& a, const SceneObject& b) {
  const Eigen::AlignedBox3f box = a.local_box();
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3f c = box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(corner));
    if ((a.pose * c - b.pose * c).norm() >= 0.003f) return true;
  }
  return false;
}

}  // namespace

RolloutTruth::RolloutTruth(const PhysicsOptions& options, int budget) : physics_(options), budget_(budget) {}

std::vector<bool> RolloutTruth::now(const std::vector<Key>& asked, const std::map<Key, bool>& stale) const {
  std::vector<bool> run(asked.size(), true);
  if (budget_ <= 0) return run;
  std::size_t fresh = 0;
  for (const Key& key : asked) fresh += stale.count(key) == 0 ? 1 : 0;
  std::size_t left = fresh >= static_cast<std::size_t>(budget_) ? 0 : static_cast<std::size_t>(budget_) - fresh;
  for (std::size_t k = 0; k < asked.size(); ++k) {
    if (stale.count(asked[k]) == 0) continue;
    if (left > 0) {
      --left;
    } else {
      run[k] = false;
    }
  }
  return run;
}

ModelSubset RolloutTruth::neighbourhood(const Scene& scene, std::size_t object, bool lift) {
  const std::size_t n = scene.objects.size();
  std::vector<Eigen::AlignedBox3f> boxes(n);
  for (std::size_t i = 0; i < n; ++i) boxes[i] = scene.objects[i].world_box();
  const auto within = [&](std::size_t a, std::size_t b, float gap) {
    Eigen::AlignedBox3f grown = boxes[a];
    grown.min().array() -= gap;
    grown.max().array() += gap;
    return grown.intersects(boxes[b]);
  };
  std::vector<bool> include(n, false);
  // A press (the rollout about a fixed panel) reaches farther out in front.
  const float reach = scene.objects[object].fixed ? kPressReach : kLocalReach;
  for (std::size_t i = 0; i < n; ++i) include[i] = !scene.objects[i].fixed && within(object, i, reach);
  include[object] = true;
  // What touches what is included comes along (piles, neighbours leaning).
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (include[i] || scene.objects[i].fixed) continue;
      for (std::size_t j = 0; j < n && !include[i]; ++j) {
        if (include[j] && !scene.objects[j].fixed && within(j, i, 0.01f)) include[i] = changed = true;
      }
    }
  }
  ModelSubset subset;
  subset.objects = include;
  // Caps move only on a panel the rollout can reach; elsewhere they are
  // static parts of their housings, and one effector is enough.
  subset.moving_caps.assign(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    if (scene.objects[i].fixed && scene.objects[i].has_cap()) subset.moving_caps[i] = within(object, i, kLocalReach);
  }
  subset.pusher = !lift;
  subset.gripper = lift;
  return subset;
}

std::map<RolloutTruth::Key, bool> RolloutTruth::settle_questions(std::vector<Key>& asked, std::vector<Task>& tasks,
                                                                 const std::map<Key, bool>& stale) const {
  const std::vector<bool> run = now(asked, stale);
  std::map<Key, bool> waiting;
  std::vector<Key> kept_keys;
  std::vector<Task> kept_tasks;
  for (std::size_t k = 0; k < asked.size(); ++k) {
    if (run[k]) {
      kept_keys.push_back(asked[k]);
      kept_tasks.push_back(std::move(tasks[k]));
    } else {
      waiting[asked[k]] = stale.at(asked[k]);
    }
  }
  asked = std::move(kept_keys);
  tasks = std::move(kept_tasks);
  return waiting;
}

std::map<RolloutTruth::Key, bool> RolloutTruth::ask(const World& world, const Scene& scene, std::vector<Key> asked,
                                                    std::vector<Task> tasks, std::map<Key, bool>& known,
                                                    std::map<Key, bool>& stale) {
  const std::map<Key, bool> waiting = settle_questions(asked, tasks, stale);
  const std::vector<bool> answers = simulate(world, scene, tasks);
  for (std::size_t k = 0; k < asked.size(); ++k) {
    known[asked[k]] = answers[k];
    stale.erase(asked[k]);
  }
  return waiting;
}

// Local worlds kept per thread. Each holds a MuJoCo model and data of a few
// megabytes (njmax² constraint numbers); neighbourhoods change as things
// move, so few are met again: 4 keep a 40-iteration kitchen push run at
// 217 MB where 64 took 486 MB, in the same time.
constexpr std::size_t kLocalWorldsPerThread = 4;

std::vector<bool> RolloutTruth::simulate(const World& world, const Scene& scene, const std::vector<Task>& tasks) {
  if (tasks.empty()) return {};
  // One byte per answer, not std::vector<bool>: the threads write their
  // answers side by side, and bits packed into one word would be a
  // read-modify-write race that can lose one of them.
  std::vector<std::uint8_t> results(tasks.size(), 0);
  std::map<std::pair<std::size_t, bool>, ModelSubset> masks;
  for (const Task& task : tasks) {
    const auto key = std::make_pair(task.object, task.lift);
    if (masks.count(key) == 0) masks[key] = neighbourhood(scene, task.object, task.lift);
  }
  const std::size_t threads =
      std::min<std::size_t>(tasks.size(), std::max(1u, std::min(std::thread::hardware_concurrency(), 4u)));
  if (locals_.size() < threads) locals_.resize(threads);
  std::atomic<std::size_t> next{0}, used{0};
  std::exception_ptr failure;
  std::mutex failure_lock;  // guards failure (the first exception of a worker)
  const auto work = [&](Locals& cache) {
    try {
      for (std::size_t t = next++; t < tasks.size(); t = next++) {
        const ModelSubset& mask = masks.at(std::make_pair(tasks[t].object, tasks[t].lift));
        auto found = cache.find(mask);
        if (found == cache.end()) {
          if (cache.size() >= kLocalWorldsPerThread) cache.clear();  // neighbourhoods come and go as things move
          found = cache.emplace(mask, World::local(world, scene, mask)).first;
        }
        World& here = *found->second;
        const Fresh fresh = [&]() -> World& {
          here.copy_state_from(world);
          ++used;
          return here;
        };
        try {
          results[t] = tasks[t].run(fresh) ? 1 : 0;
        } catch (const PhysicsDiverged&) {
          results[t] = 0;  // a rollout MuJoCo could not integrate shows no effect
        }
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_lock);
      if (!failure) failure = std::current_exception();
      next = tasks.size();
    }
  };
  // Each rollout is a pure function of the world's state and of which
  // objects its local world holds: the answers do not depend on how the
  // tasks were shared among the threads, or on what a local world simulated
  // before (copy_state_from resets all that mj_step reads).
  std::vector<std::thread> pool;
  for (std::size_t k = 1; k < threads; ++k) pool.emplace_back(work, std::ref(locals_[k]));
  work(locals_[0]);
  for (std::thread& t : pool) t.join();
  rollouts_ += used;
  if (failure) std::rethrow_exception(failure);
  return {results.begin(), results.end()};
}

std::vector<std::uint8_t> RolloutTruth::push(const World& world, const Scene& scene,
                                             const std::vector<SurfacePoint>& points) {
  std::vector<std::uint8_t> truth(points.size(), 0);
  std::map<Key, Group> groups;
  // On an object the gripper can close across, where along a face the
  // fingertip lands changes little; on a wider one (a bowl's rim or its
  // flank, a toy car's bonnet or its cabin) it does: a question per cell.
  std::vector<std::optional<bool>> wide(scene.objects.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SurfacePoint& p = points[i];
    if (p.object < 0 || scene.objects[static_cast<std::size_t>(p.object)].fixed) continue;
    const auto o = static_cast<std::size_t>(p.object);
    const SceneObject& object = scene.objects[o];
    if (!wide[o]) wide[o] = !lift_axes(object, physics_.options()).along.has_value();
    const Eigen::Vector3f n = world_normal(object, p.part, p.world);
    const Eigen::Vector2f d = push_stroke_direction(p.world, n);
    const int bin = static_cast<int>(std::floor(std::atan2(d.y(), d.x()) / kBinRadians));
    Group& g = groups[{p.object, push_is_on_top(n) ? 1 : 0, bin, *wide[o] ? push_cell(object, p.world) : 0}];
    g.members.push_back(i);
    g.sum += p.world;
    g.normal_sum += n;
  }
  // A handful of points at the edge of a face, whose normals the sensor's
  // noise tips into the next direction bin, take the answer of the nearest
  // bin of the same face kind already known, rather than a rollout each.
  std::map<Key, bool> borrowed;
  for (const auto& [key, g] : groups) {
    if (push_.count(key) > 0 || g.members.size() >= kFewPoints) continue;
    const auto [object, top, bin, cell] = key;
    for (const int step : {1, -1, 2, -2}) {
      const auto near = push_.find(Key{object, top, bin + step, cell});
      if (near != push_.end()) {
        borrowed[key] = near->second;
        break;
      }
    }
  }
  std::vector<Key> asked;
  std::vector<Task> tasks;
  for (const auto& [key, g] : groups) {
    if (push_.count(key) > 0 || borrowed.count(key) > 0) continue;
    // Where the group is pushed: the member nearest its mean.
    const Eigen::Vector3f at = points[nearest_to_mean(g, points)].world;
    const Eigen::Vector3f normal = g.normal_sum.normalized();
    const auto object = static_cast<std::size_t>(std::get<0>(key));
    asked.push_back(key);
    tasks.push_back({object, false, [this, at, normal, object, &scene](const Fresh& fresh) {
                       return physics_.push_displacement(fresh(), scene, at, normal, object, kVisibleMove) >=
                              kVisibleMove;
                     }});
  }
  const std::map<Key, bool> waiting = ask(world, scene, std::move(asked), std::move(tasks), push_, stale_push_);
  for (const auto& [key, g] : groups) {
    const auto lent = borrowed.find(key);
    const auto old = waiting.find(key);
    if (!(lent != borrowed.end() ? lent->second : old != waiting.end() ? old->second : push_.at(key))) continue;
    for (const std::size_t i : g.members) truth[i] = 1;
  }
  return truth;
}

std::vector<std::uint8_t> RolloutTruth::lift(const World& world, const Scene& scene,
                                             const std::vector<SurfacePoint>& points) {
  std::map<Key, Group> groups;
  // An object the gripper can close across is grasped centred across it
  // wherever the lift aims (the grasp planner's choice), so only which half
  // of its length it aims at matters (a mug's handle end or the other): a
  // question per half for its top and one per half for its sides. On a
  // wider object where the lift aims matters in every direction (a bowl's
  // rim can be held, its middle not; a toy car by its cabin but not by its
  // bonnet): a question per 3 cm cell of it.
  std::vector<std::optional<LiftAxes>> axes(scene.objects.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SurfacePoint& p = points[i];
    if (p.object < 0 || scene.objects[static_cast<std::size_t>(p.object)].fixed) continue;
    const auto o = static_cast<std::size_t>(p.object);
    if (!axes[o]) axes[o] = lift_axes(scene.objects[o], physics_.options());
    Key key;
    if (axes[o]->along) {
      const bool top = push_is_on_top(world_normal(scene.objects[o], p.part, p.world));
      key = {p.object, top ? kNarrowTop : kNarrowSide, (p.world - axes[o]->centre).dot(*axes[o]->along) >= 0.0f ? 1 : 0,
             0};
    } else {
      const Eigen::Vector3i cell = (p.world / kCell).array().floor().cast<int>();
      key = {p.object, cell.x(), cell.y(), cell.z()};
    }
    Group& g = groups[key];
    g.members.push_back(i);
    g.sum += p.world;
  }
  return answer_lifts(world, scene, points, groups);
}

std::vector<std::uint8_t> RolloutTruth::push_at(const World& world, const Scene& scene,
                                                const std::vector<SurfacePoint>& targets,
                                                const std::vector<Eigen::Vector3f>& normals) {
  AFFMAP_CHECK(normals.size() == targets.size());
  std::vector<std::uint8_t> truth(targets.size(), 0);
  std::map<Key, Group> groups;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const SurfacePoint& p = targets[i];
    if (p.object < 0 || scene.objects[static_cast<std::size_t>(p.object)].fixed) continue;
    const Eigen::Vector3f n = unit_or_up(normals[i]);
    const Eigen::Vector2f d = push_stroke_direction(p.world, n);
    const int bin = static_cast<int>(std::floor(std::atan2(d.y(), d.x()) / kBinRadians));
    const SceneObject& object = scene.objects[static_cast<std::size_t>(p.object)];
    Group& g = groups[{p.object, kPushTarget + (push_is_on_top(n) ? 1 : 0), bin, target_cell(object, p.world)}];
    g.members.push_back(i);
    g.sum += p.world;
    g.normal_sum += n;
  }
  std::vector<Key> asked;
  std::vector<Task> tasks;
  for (const auto& [key, g] : groups) {
    if (push_.count(key) > 0) continue;
    // The robot's own push: at the target, along the target's normal.
    const std::size_t at_member = nearest_to_mean(g, targets);
    const Eigen::Vector3f at = targets[at_member].world;
    const Eigen::Vector3f normal = unit_or_up(normals[at_member]);
    const auto object = static_cast<std::size_t>(std::get<0>(key));
    asked.push_back(key);
    tasks.push_back({object, false, [this, at, normal, object, &scene](const Fresh& fresh) {
                       return physics_.push_displacement(fresh(), scene, at, normal, object, kVisibleMove) >=
                              kVisibleMove;
                     }});
  }
  mark(groups, ask(world, scene, std::move(asked), std::move(tasks), push_, stale_push_), push_, truth);
  return truth;
}

std::vector<std::uint8_t> RolloutTruth::lift_at(const World& world, const Scene& scene,
                                                const std::vector<SurfacePoint>& targets) {
  std::map<Key, Group> groups;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const SurfacePoint& p = targets[i];
    if (p.object < 0 || scene.objects[static_cast<std::size_t>(p.object)].fixed) continue;
    const SceneObject& object = scene.objects[static_cast<std::size_t>(p.object)];
    Group& g = groups[{p.object, kLiftTarget, target_cell(object, p.world), 0}];
    g.members.push_back(i);
    g.sum += p.world;
  }
  return answer_lifts(world, scene, targets, groups);
}

std::vector<std::uint8_t> RolloutTruth::answer_lifts(const World& world, const Scene& scene,
                                                     const std::vector<SurfacePoint>& points,
                                                     const std::map<Key, internal::TruthGroup>& groups) {
  std::vector<std::uint8_t> truth(points.size(), 0);
  std::vector<Key> asked;
  std::vector<Task> tasks;
  for (const auto& [key, g] : groups) {
    if (lift_.count(key) > 0) continue;
    const Eigen::Vector3f at = points[nearest_to_mean(g, points)].world;
    asked.push_back(key);
    tasks.push_back({static_cast<std::size_t>(std::get<0>(key)), true,
                     [this, at, &scene](const Fresh& fresh) { return physics_.lift_holds(fresh(), scene, at); }});
  }
  mark(groups, ask(world, scene, std::move(asked), std::move(tasks), lift_, stale_lift_), lift_, truth);
  return truth;
}

namespace {

/// Where a press at a cap aims: the middle of its outer face, and the
/// face's outward normal (world frame).
std::pair<Eigen::Vector3f, Eigen::Vector3f> cap_face(const SceneObject& object, std::size_t part) {
  const Eigen::Vector3f inward = cap_axis(object, part);
  const Eigen::Vector3f half = object.parts[part].shape.half_extents();
  const float depth = object.parts[part].shape.kind() == ShapeKind::sphere ? half.x() : inward.cwiseAbs().dot(half);
  const Eigen::Isometry3f pose = object.part_pose(part);
  return {pose * (-depth * inward), -(pose.linear() * inward)};
}

/// The region a press at a cap sweeps: the cap and kPressReach out in front.
Eigen::AlignedBox3f press_region(const SceneObject& object, std::size_t part) {
  const auto [face, outward] = cap_face(object, part);
  Eigen::AlignedBox3f region = object.part_world_box(part);
  region.extend(region.min() + kPressReach * outward).extend(region.max() + kPressReach * outward);
  region.min().array() -= kSideMargin;
  region.max().array() += kSideMargin;
  return region;
}

}  // namespace

std::vector<std::uint8_t> RolloutTruth::press(const World& world, const Scene& scene,
                                              const std::vector<SurfacePoint>& points) {
  std::vector<std::uint8_t> truth(points.size(), 0);
  std::map<Key, std::vector<std::size_t>> caps;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const SurfacePoint& p = points[i];
    if (p.object < 0) continue;
    const SceneObject& object = scene.objects[static_cast<std::size_t>(p.object)];
    if (object.parts[p.part].role != PartRole::cap) continue;
    caps[{p.object, static_cast<int>(p.part), 0, 0}].push_back(i);
  }
  std::vector<Key> asked;
  std::vector<Task> tasks;
  for (const auto& [key, members] : caps) {
    if (press_.count(key) > 0) continue;
    const auto object = static_cast<std::size_t>(std::get<0>(key));
    const auto [face, outward] = cap_face(scene.objects[object], static_cast<std::size_t>(std::get<1>(key)));
    asked.push_back(key);
    tasks.push_back({object, false, [this, face = face, outward = outward, &scene](const Fresh& fresh) {
                       return physics_.press_activates(fresh(), scene, face, outward);
                     }});
  }
  const std::map<Key, bool> waiting = ask(world, scene, std::move(asked), std::move(tasks), press_, stale_press_);
  for (const auto& [key, members] : caps) {
    const auto old = waiting.find(key);
    if (!(old != waiting.end() ? old->second : press_.at(key))) continue;
    for (const std::size_t i : members) truth[i] = 1;
  }
  return truth;
}

void RolloutTruth::forget(const Scene& before, const Scene& after) {
  std::vector<Eigen::AlignedBox3f> changed;
  std::vector<bool> moved_objects(after.objects.size(), false);
  for (std::size_t i = 0; i < after.objects.size(); ++i) {
    if (!moved(before.objects[i], after.objects[i])) continue;
    moved_objects[i] = true;
    changed.push_back(before.objects[i].world_box());
    changed.push_back(after.objects[i].world_box());
  }
  if (changed.empty()) return;
  const auto meets = [&](const Eigen::AlignedBox3f& region) {
    return std::any_of(changed.begin(), changed.end(), [&](const Eigen::AlignedBox3f& c) { return c.intersects(region); });
  };
  for (auto it = push_.begin(); it != push_.end();) {
    const auto [object, top, bin, unused] = it->first;
    (void)top, (void)unused;
    // What a push of this face can meet: the object's box swept back along
    // the approach and forward along the first centimetres of the stroke.
    const float angle = (static_cast<float>(bin) + 0.5f) * kBinRadians;
    const Eigen::Vector3f d(std::cos(angle), std::sin(angle), 0.0f);
    const Eigen::AlignedBox3f box = after.objects[static_cast<std::size_t>(object)].world_box();
    Eigen::AlignedBox3f region = box;
    region.extend(box.min() + d * kStrokeReach).extend(box.max() + d * kStrokeReach);
    region.extend(box.min() - d * kApproachReach).extend(box.max() - d * kApproachReach);
    region.min().array() -= kSideMargin;
    region.max().array() += kSideMargin;
    if (moved_objects[static_cast<std::size_t>(object)]) {
      it = push_.erase(it);
    } else if (meets(region)) {
      stale_push_[it->first] = it->second;
      it = push_.erase(it);
    } else {
      ++it;
    }
  }
  for (auto it = stale_push_.begin(); it != stale_push_.end();) {
    it = moved_objects[static_cast<std::size_t>(std::get<0>(it->first))] ? stale_push_.erase(it) : std::next(it);
  }
  for (auto it = lift_.begin(); it != lift_.end();) {
    const int object = std::get<0>(it->first);
    Eigen::AlignedBox3f region = after.objects[static_cast<std::size_t>(object)].world_box();
    region.min().array() -= kLiftNeighbourhood;
    region.max().array() += kLiftNeighbourhood;
    if (moved_objects[static_cast<std::size_t>(object)]) {
      it = lift_.erase(it);
    } else if (meets(region)) {
      stale_lift_[it->first] = it->second;
      it = lift_.erase(it);
    } else {
      ++it;
    }
  }
  for (auto it = stale_lift_.begin(); it != stale_lift_.end();) {
    it = moved_objects[static_cast<std::size_t>(std::get<0>(it->first))] ? stale_lift_.erase(it) : std::next(it);
  }
  // A panel is fixed: its caps' answers change only with what stands in front.
  for (auto it = press_.begin(); it != press_.end();) {
    const auto [object, part, a, b] = it->first;
    (void)a, (void)b;
    if (meets(press_region(after.objects[static_cast<std::size_t>(object)], static_cast<std::size_t>(part)))) {
      stale_press_[it->first] = it->second;
      it = press_.erase(it);
    } else {
      ++it;
    }
  }
}

namespace {

nlohmann::json entries(const std::map<std::tuple<int, int, int, int>, bool>& answers) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [key, value] : answers) {
    out.push_back({std::get<0>(key), std::get<1>(key), std::get<2>(key), std::get<3>(key), value});
  }
  return out;
}

std::map<std::tuple<int, int, int, int>, bool> read_entries(const nlohmann::json& list) {
  std::map<std::tuple<int, int, int, int>, bool> out;
  for (const nlohmann::json& e : list) {
    if (!e.is_array() || e.size() != 5 || !e[4].is_boolean()) {
      throw Error("sim state: \"truth\" entries must be [object, a, b, c, value]");
    }
    for (int k = 0; k < 4; ++k) {
      if (!e[static_cast<std::size_t>(k)].is_number_integer()) throw Error("sim state: \"truth\" entries must be [object, a, b, c, value]");
    }
    out[{e[0].get<int>(), e[1].get<int>(), e[2].get<int>(), e[3].get<int>()}] = e[4].get<bool>();
  }
  return out;
}

}  // namespace

nlohmann::json RolloutTruth::state() const {
  return {{"push", entries(push_)},
          {"lift", entries(lift_)},
          {"stale_push", entries(stale_push_)},
          {"stale_lift", entries(stale_lift_)},
          {"press", entries(press_)},
          {"stale_press", entries(stale_press_)}};
}

void RolloutTruth::restore(const nlohmann::json& state) {
  if (!state.is_object() || !state.contains("push") || !state.contains("lift") || !state.at("push").is_array() ||
      !state.at("lift").is_array()) {
    throw Error("sim state: \"truth\" must hold {\"push\": [...], \"lift\": [...]}");
  }
  std::map<Key, bool> push = read_entries(state.at("push"));
  std::map<Key, bool> lift = read_entries(state.at("lift"));
  const auto optional = [&](const char* key) {
    if (!state.contains(key)) return std::map<Key, bool>{};
    if (!state.at(key).is_array()) throw Error(std::string("sim state: \"truth\" field ") + key + " must be a list");
    return read_entries(state.at(key));
  };
  std::map<Key, bool> stale_push = optional("stale_push"), stale_lift = optional("stale_lift");
  std::map<Key, bool> press = optional("press"), stale_press = optional("stale_press");
  push_ = std::move(push);
  lift_ = std::move(lift);
  stale_push_ = std::move(stale_push);
  stale_lift_ = std::move(stale_lift);
  press_ = std::move(press);
  stale_press_ = std::move(stale_press);
}

}  // namespace affmap::robot::sim
