#pragma once
/// @file
/// The scene's physics: the MuJoCo model generated from the scene (mjcf.h),
/// loaded through MuJoCo's virtual file system, and its state.
///
/// Objects at rest sleep while a motion happens elsewhere: an object far
/// from the end effector and from everything moving takes no part in
/// contacts and keeps its exact pose and velocity, and it wakes as soon as
/// something moving comes within a few centimetres of it (sleep_outside()).
/// That is what game and robotics engines do to islands at rest; it makes a
/// push cost what the objects it reaches cost, not what the whole table does.
///
/// Not thread-safe; one World per thread. Copies are independent (their own
/// model and data): what the ground truth's rollouts use.

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json_fwd.hpp>

#include "engine/core/error.h"
#include "robot/sim/mjcf.h"
#include "robot/sim/physics_options.h"
#include "robot/sim/scene.h"

struct mjModel_;
struct mjData_;

namespace affmap::robot::sim {

/// Which end effector.
enum class Effector { pusher, gripper };

/// MuJoCo found accelerations it could not integrate (a contact the solver
/// could not resolve); the world is back where the failed step started.
class PhysicsDiverged : public Error {
 public:
  PhysicsDiverged(const std::string& message, int object) : Error(message), object_(object) {}
  /// The scene object whose accelerations were bad; -1 when not an object.
  int object() const { return object_; }

 private:
  int object_;
};

class World {
 public:
  /// Builds the model of `scene`, checks that no two objects interpenetrate
  /// and lets the scene settle; every movable object must stay where the
  /// scene puts it (within 1 cm and 10°).
  /// @throw affmap::Error when the model does not compile, objects overlap
  ///        (naming both), or an object does not rest where it is put
  ///        (naming it and how far it went)
  World(const Scene& scene, const PhysicsOptions& options);
  /// Builds and settles the scene's physics without checking where things
  /// came to rest (`affmap sim settle` writes that into a scene file).
  /// @throw affmap::Error when the model does not compile
  static World settled_anyhow(const Scene& scene, const PhysicsOptions& options);
  World(const World& other);
  World& operator=(const World& other);

  /// A world of the same scene that holds only `subset` of it (some movable
  /// objects, every fixed one, the caps that may move, one or both end
  /// effectors), in `full`'s state: what a rollout about a few objects steps,
  /// at the cost of those objects instead of the whole table's. Not
  /// validated or settled (its state is `full`'s).
  /// @throw affmap::Error when the model does not compile
  static std::unique_ptr<World> local(const World& full, const Scene& scene, const ModelSubset& subset);

  /// Becomes `other`'s state (a world of the same scene, full or local):
  /// the objects both have, the caps, the arm, the time, all awake unless
  /// asleep in `other`. Cheaper than a copy: what a rollout starts from.
  void copy_state_from(const World& other);
  /// Whether object i is simulated here (fixed objects always are).
  bool has(std::size_t object) const { return bodies_[object].present; }
  ~World();

  const PhysicsOptions& options() const { return options_; }
  /// Simulated time of the physics, seconds.
  double time() const;

  /// Steps the physics `steps` times (sleeping objects stay as they are).
  /// @throw PhysicsDiverged naming the body whose accelerations were bad,
  ///        with the world as it was before the step that failed
  void step(int steps = 1);
  /// Calls `observer` with the world after every `every` steps of step()
  /// (a paced simulator's camera following the motion); it must only read
  /// the world. An empty observer: none. Neither a copy nor an assignment
  /// of the world takes or changes it.
  void observe_steps(std::function<void(const World&)> observer, int every);
  /// Steps until every awake object is at rest — no point of it moved
  /// faster than options().rest_speed on average over the last 20 ms (soft
  /// contacts tremble; what matters is that nothing goes anywhere) — or for
  /// at most `max_seconds`. Returns whether it came to rest.
  bool settle(double max_seconds);

  /// Objects whose bounding spheres are all outside `region` (grown by
  /// 3 cm), and not within 1 cm of an object that is not, sleep until
  /// something moving comes near them or wake_all().
  void sleep_outside(const Eigen::AlignedBox3d& region);
  void wake_all();
  /// How many objects sleep now.
  std::size_t sleeping() const;

  /// World pose of object i's frame (fixed objects: the scene's pose).
  Eigen::Isometry3d pose(std::size_t object) const;
  /// Puts movable object i at `pose`, at rest (the experimenter's hand).
  void place(std::size_t object, const Eigen::Isometry3d& pose);
  /// Travel of a cap into its housing, metres (part `part` of object `object`).
  double cap_travel(std::size_t object, std::size_t part) const;
  /// The deepest travel of any cap into its housing now, metres.
  double deepest_cap_travel() const;
  /// Writes the objects' and caps' poses into the scene (for rendering).
  void write_poses(Scene& scene) const;
  /// Objects (indices) with a geom in contact with the effector now.
  std::vector<int> touching(Effector effector) const;
  /// An object whose geoms penetrate those of object i by more than
  /// `depth` metres now (after recomputing the contacts), or -1.
  int overlapping(std::size_t object, double depth);

  // --- End effectors ---------------------------------------------------------
  /// Teleports an effector (nothing held) to a position and yaw, at rest,
  /// its servo holding it there; the gripper's fingers at `opening`.
  void put(Effector effector, const Eigen::Vector3d& position, double yaw = 0.0, double opening = 0.0);
  /// Sends an effector back to where it waits (see mjcf.h).
  void park(Effector effector);
  /// Turns the pusher's finger so that it rises from the fingertip along
  /// `along` (unit, world frame): straight up for pushes and downward
  /// presses (the finger of the model as built), back along the stroke for a
  /// horizontal press, as a gripper pointed into a panel. Kept between
  /// steps; the scene's state does not hold it (Physics turns it back up:
  /// straight up is exactly the finger as built).
  /// @throw affmap::Error when `along` is not a unit vector, or without a pusher
  void point_finger(const Eigen::Vector3d& along);
  /// The servo's target position and yaw.
  void command(Effector effector, const Eigen::Vector3d& position, double yaw = 0.0);
  /// The fingers' target opening, metres.
  void command_fingers(double opening);
  /// Where the effector is (its origin: the fingertip's centre, the point
  /// between the gripper's fingertips), world frame.
  Eigen::Vector3d position(Effector effector) const;
  /// Distance between the gripper's finger pads, metres.
  double opening() const;

  /// qpos, qvel, act, ctrl, the warm-start accelerations and the time:
  /// everything MuJoCo needs to continue bit for bit (same build).
  nlohmann::json state() const;
  /// @throw affmap::Error naming the field when the state does not fit this model
  void restore(const nlohmann::json& state);

  /// The generated MJCF (for `affmap sim mjcf` and tests).
  const std::string& mjcf() const { return mjcf_; }

 private:
  struct ModelDeleter {
    void operator()(mjModel_* m) const;
  };
  struct DataDeleter {
    void operator()(mjData_* d) const;
  };
  struct Body {
    bool present = true;  // false: a movable object left out of a local world
    int body = -1;      // MuJoCo body id, -1 for fixed objects and absent ones
    int qpos = -1;      // address of the free joint's qpos (7) and qvel (6)
    int dof = -1;
    double radius = 0;  // bounding radius of the body's geoms around its origin
    std::vector<int> geoms;
    std::string name;   // the scene object's
  };
  struct Cap {
    std::size_t object = 0, part = 0;
    int body = -1, joint = -1, qpos = -1;
    Eigen::Isometry3d rest = Eigen::Isometry3d::Identity();  // in the object's frame
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();          // into the housing, cap frame
  };
  struct Servo {
    int joints[4] = {-1, -1, -1, -1};  // qpos addresses
    int dofs[4] = {-1, -1, -1, -1};
    int actuators[4] = {-1, -1, -1, -1};
    int body = -1;
    double mass = 0;
  };

  struct LocalTag {};
  struct UncheckedTag {};
  World(const Scene& scene, const PhysicsOptions& options, UncheckedTag);
  World(const Scene& scene, const PhysicsOptions& options, const ModelSubset& subset, LocalTag);
  void index(const Scene& scene, const ModelSubset& subset);
  void check_overlaps(const Scene& scene) const;
  void check_rest(const Scene& scene, const std::vector<Eigen::Isometry3d>& start) const;
  void wake_near_motion();
  /// Rebuilds the model with twice the contact buffer and steps again from
  /// the state the step started from.
  void grow();
  /// Puts back what the last step started from (MuJoCo resets a diverged step's data).
  void restore_saved();
  void set_asleep(std::size_t object, bool asleep);
  double speed(std::size_t object) const;
  /// The box around object i's geoms' bounding spheres, world frame (as of
  /// the last kinematics).
  Eigen::AlignedBox3d box(std::size_t object) const;
  Eigen::AlignedBox3d effector_box(Effector effector) const;
  /// Awake objects' poses, to measure how far they went.
  std::vector<Eigen::Isometry3d> awake_poses() const;
  const Servo& servo(Effector effector) const;

  PhysicsOptions options_;
  std::string mjcf_;
  std::unique_ptr<mjModel_, ModelDeleter> model_;
  std::unique_ptr<mjData_, DataDeleter> data_;
  std::vector<Body> bodies_;            // per scene object
  std::vector<Eigen::Isometry3d> fixed_poses_;
  std::vector<Cap> caps_;
  std::vector<int> geom_object_;        // per geom: scene object index, -1 for effectors
  std::vector<int> contype_, conaffinity_;  // the model's, to wake a sleeper
  Servo pusher_, gripper_;
  int finger_actuator_ = -1;
  int finger_qpos_[2] = {-1, -1};
  int finger_dof_[2] = {-1, -1};
  int finger_geom_ = -1;  // the pusher's capsule, -1 without a pusher
  Eigen::Vector3d finger_pos_ = Eigen::Vector3d::Zero();  // its centre, orientation and length as built
  Eigen::Vector4d finger_quat_ = Eigen::Vector4d(1, 0, 0, 0);
  double finger_length_ = 0;
  unsigned char finger_sameframe_ = 0;
  std::vector<bool> asleep_;
  std::vector<double> sleep_qpos_, sleep_qvel_;  // 7 and 6 per object
  std::function<void(const World&)> step_observer_;
  int observe_every_ = 0, steps_since_observed_ = 0;
  struct Saved {
    double time = 0;
    std::vector<double> qpos, qvel, act, warm, ctrl, applied;
  } saved_;
};

}  // namespace affmap::robot::sim
