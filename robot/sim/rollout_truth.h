#pragma once
/// @file
/// The simulator's ground truth of push and lift: what the robot's
/// primitive does there, found by simulating it (a MuJoCo rollout on a copy
/// of the world), never what an object is declared to be. For the metrics
/// only: nothing of it reaches the learner.
///
/// - push: a point affords push when the push primitive applied at it, into
///   the surface there (Physics::push_displacement), moves the object it
///   lies on by at least 2 cm somewhere (a stroke stopped after a few
///   millimetres by a chain of objects, or stalled by a heavy one, moves
///   nothing anyone can see). Points that share an object, a kind of face
///   (top or side, as the push tells them apart) and a stroke direction
///   within the same 30° are decided together by one rollout at the member
///   nearest to their mean; on an object wider than the gripper opens (a
///   bowl: its rim and its flank push differently), only those within the
///   same 3 cm cell of it. A group of fewer than 12 points (a face's edge,
///   its normals tipped into the next bin by the sensor's noise) takes the
///   answer of the nearest bin of its face kind and cell already known.
/// - press: a point affords press when it lies on a cap that the press
///   primitive aimed at the middle of the cap's face (from in front of it,
///   the finger held level for a face, as the robot's is) switches: one
///   rollout per cap. Pressing next to a cap can switch it too (the
///   fingertip is 1 cm wide); those points are not counted, as a person
///   would not call a panel's housing pressable.
/// - lift: a point affords lift when the lift primitive aimed there holds
///   the object it lies on when it has risen to the lift height
///   (Physics::lift_holds: the robot's own lift, without reach limits). An
///   object the gripper can close across is grasped centred across it
///   wherever the lift aims, so what matters is which half of its length
///   the lift aims at (a mug's handle end or the other): the top points of
///   each half are decided by one lift, and its side points by another; on
///   a wider object (a bowl, whose rim may be held but not its middle) the
///   points in one 3 cm cell are decided together. Each group by a lift at
///   its member nearest to the group's mean.
///
/// Each answer is remembered while nothing near it moves: after an action or
/// a reset, forget() drops the answers about the objects that moved (3 mm or
/// more) and those whose primitive could meet where a moved object was or is
/// now — for a push, the face's box swept 10 cm back along its approach and
/// 5 cm along its stroke; for a lift, 6 cm around the object (its fingers);
/// for a press, what stands within 20 cm in front of the cap —
/// so an iteration costs the rollouts of what changed, not of the whole
/// scene; after the first frame at most a budget of rollouts is simulated per
/// question (SimOptions::truth_budget), the other dropped answers serving
/// as they were until their turn. A rollout simulates only the objects it can meet (those within
/// 10 cm of the one it is about, and what touches them: World::local), and
/// the rollouts of one question run on as many threads as there are cores
/// (at most 4), each on its own copies. A push's stroke is shortened to what
/// the arm reaches, as the robot's is; where no arm reaches the target at
/// all, the whole stroke is simulated (the explorer never acts there, and
/// what the object would do says nothing about the arm).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <tuple>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "robot/sim/physics.h"
#include "robot/sim/scene.h"
#include "robot/sim/world.h"

namespace affmap::robot::sim {

namespace internal {
/// Points decided together by one rollout (rollout_truth.cpp).
struct TruthGroup;
}  // namespace internal

/// A world point (metres) on part `part` of object `object` (-1: on nothing).
struct SurfacePoint {
  int object = -1;
  std::size_t part = 0;
  Eigen::Vector3f world = Eigen::Vector3f::Zero();
};

class RolloutTruth {
 public:
  /// A push that moves no point of the object this far did not move it in
  /// any way a sensor (or a person) can tell. Metres.
  static constexpr double kVisibleMove = 0.02;

  /// @param budget rollouts per question after the first (0: no limit; see
  ///        SimOptions::truth_budget)
  /// @throw affmap::Error when the options do not validate
  explicit RolloutTruth(const PhysicsOptions& options, int budget = 0);

  /// One value per point: 1 where a push moves its object. `world` and
  /// `scene` are not changed.
  std::vector<std::uint8_t> push(const World& world, const Scene& scene, const std::vector<SurfacePoint>& points);
  /// One value per point: 1 on objects a lift holds.
  std::vector<std::uint8_t> lift(const World& world, const Scene& scene, const std::vector<SurfacePoint>& points);
  /// One value per point: 1 on a cap that a press at the middle of its face
  /// switches (the screen would turn green); 0 elsewhere.
  std::vector<std::uint8_t> press(const World& world, const Scene& scene, const std::vector<SurfacePoint>& points);

  /// The truth at the robot's own targets (a supervoxel's centroid, where it
  /// aims), one value per target: a push along `normals` (world frame, the
  /// target's, as the robot pushes) moves the object the target lies on by
  /// kVisibleMove; a lift aimed at the target holds it. No grouping by face
  /// or half: each target is its own question, and targets in one
  /// kTargetCell cell of an object (and, for a push, of the same face kind
  /// and 30° of stroke direction) share the rollout aimed at the one nearest
  /// their mean, remembered and forgotten as the grouped answers are.
  std::vector<std::uint8_t> push_at(const World& world, const Scene& scene, const std::vector<SurfacePoint>& targets,
                                    const std::vector<Eigen::Vector3f>& normals);
  std::vector<std::uint8_t> lift_at(const World& world, const Scene& scene, const std::vector<SurfacePoint>& targets);
  /// The cell of push_at() and lift_at(): a supervoxel's centroid moves by
  /// a few millimetres between two frames of an unchanged scene. Metres.
  static constexpr float kTargetCell = 0.02f;

  /// Drops what may have changed between the poses of `before` and those of
  /// `after` (the same scene's objects).
  void forget(const Scene& before, const Scene& after);

  /// How many rollouts were simulated so far (for benchmarks and tests).
  std::size_t rollouts() const { return rollouts_; }

  /// The remembered answers, to resume a run exactly.
  nlohmann::json state() const;
  /// @throw affmap::Error naming the field when the state is malformed
  void restore(const nlohmann::json& state);

 private:
  /// push: object, top face or not, stroke direction bin, cell (0 on an
  /// object the gripper closes across), or for push_at() object, 2 + top
  /// face or not, bin, target cell; lift: object and the cell's indices, or
  /// object, top face or side (the least ints), which half, 0, or for
  /// lift_at() object, the least int + 2, target cell, 0.
  using Key = std::tuple<int, int, int, int>;

  /// A rollout's world, fresh from the state asked about, as often as it is called.
  using Fresh = std::function<World&()>;
  struct Task {
    std::size_t object;  // what the rollout is about
    bool lift;           // a lift (the gripper), else a push (the fingertip)
    std::function<bool(const Fresh&)> run;
  };
  /// Local worlds (World::local) by what they hold, one set per thread.
  using Locals = std::map<ModelSubset, std::unique_ptr<World>>;
  /// What a rollout about `object` simulates.
  static ModelSubset neighbourhood(const Scene& scene, std::size_t object, bool lift);
  /// Runs the tasks on local copies of `world`, on up to 4 threads.
  /// @throw what a rollout throws
  std::vector<bool> simulate(const World& world, const Scene& scene, const std::vector<Task>& tasks);

  /// Which of `asked` to simulate now: all those without a stale answer,
  /// and of the others as many as the budget leaves, in key order (the rest
  /// keep their stale answers and are asked again next time).
  std::vector<bool> now(const std::vector<Key>& asked, const std::map<Key, bool>& stale) const;
  /// Keeps in `asked` and `tasks` what runs now; returns the stale answers
  /// of the others, to use this time.
  std::map<Key, bool> settle_questions(std::vector<Key>& asked, std::vector<Task>& tasks,
                                       const std::map<Key, bool>& stale) const;
  /// Asks a lift per group (at its member nearest the group's mean) that is
  /// not known yet; one value per point: 1 where its group's lift holds.
  std::vector<std::uint8_t> answer_lifts(const World& world, const Scene& scene,
                                         const std::vector<SurfacePoint>& points,
                                         const std::map<Key, internal::TruthGroup>& groups);
  /// Simulates what runs now of `asked` (one task each) into `known`,
  /// dropping those from `stale`; returns the stale answers of the others,
  /// to use this time.
  std::map<Key, bool> ask(const World& world, const Scene& scene, std::vector<Key> asked, std::vector<Task> tasks,
                          std::map<Key, bool>& known, std::map<Key, bool>& stale);

  Physics physics_;
  int budget_ = 0;
  /// press: object (the panel), the cap's part, 0, 0.
  std::map<Key, bool> push_, lift_, press_;
  /// Answers dropped because a neighbour moved: used until asked again.
  std::map<Key, bool> stale_push_, stale_lift_, stale_press_;
  std::vector<Locals> locals_;
  std::size_t rollouts_ = 0;
};

}  // namespace affmap::robot::sim
