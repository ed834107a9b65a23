#pragma once
/// @file
/// The MuJoCo model (MJCF) of a scene, generated from the scene file so that
/// the file stays the one description of the world:
/// - a fixed object becomes static geoms of the world body (a floor, a
///   level box 2 m wide or more, the plane of its top); each of its
///   button caps a body on a spring-loaded slide joint along the cap's axis
///   (into its housing), which the primitives press;
/// - a movable object becomes a body with a free joint, one geom per part,
///   its mass from the scene's mass or density, its friction and restitution;
/// - the arm is two end effectors that are not part of the scene: the pusher
///   (a fingertip capsule on three slide joints) and the gripper (a palm and
///   two fingers on slide joints, on three slides and a yaw hinge), each
///   driven by force-bounded position servos (PhysicsOptions).
///
/// Names: object i is body "object_<i>" (movable) or geoms "fixed_<i>_<p>";
/// the cap that is part p of object i is body and joint "cap_<i>_<p>"; the
/// effectors' bodies, joints and actuators are in kPusher…, kGripper….

#include <string>
#include <tuple>
#include <vector>

#include "robot/sim/physics_options.h"
#include "robot/sim/scene.h"

namespace affmap::robot::sim {

std::string object_body_name(std::size_t object);
std::string cap_name(std::size_t object, std::size_t part);

inline constexpr const char* kPusher = "pusher";
inline constexpr const char* kPusherJoints[3] = {"pusher_x", "pusher_y", "pusher_z"};
inline constexpr const char* kGripper = "gripper";
inline constexpr const char* kGripperJoints[4] = {"gripper_x", "gripper_y", "gripper_z", "gripper_yaw"};
inline constexpr const char* kFingerJoints[2] = {"finger_left", "finger_right"};
inline constexpr const char* kFingerActuator = "fingers";

/// Where the end effectors wait when they are not in use (world frame):
/// behind and above the robot, far from anything.
Eigen::Vector3d pusher_park();
Eigen::Vector3d gripper_park();

/// Length of the gripper's fingers below the palm, metres.
inline constexpr double kFingerLength = 0.05;
/// The pusher's finger: a capsule of tip_radius rising this far from the
/// fingertip's centre (World::point_finger turns it). Metres.
inline constexpr double kPusherLength = 0.08;
/// Thickness of a finger (along the closing axis), metres.
inline constexpr double kFingerThickness = 0.01;

/// The pressing axis of a cap in the cap's own frame, pointing into its
/// housing (toward the centre of the fixed object it belongs to): a
/// cylinder's axis, a box's thinnest axis, a sphere's line to that centre.
Eigen::Vector3f cap_axis(const SceneObject& object, std::size_t part);

/// Whether part `part` of a fixed object is a floor: a level box at least
/// 2 m wide both ways, simulated as the (infinite) plane of its top face.
bool is_floor(const SceneObject& object, std::size_t part);

/// Volume of a primitive, m³.
double volume(const Shape& shape);

/// What of the scene and the arm a model holds (default: everything). A
/// rollout about one object needs its neighbours, one end effector and no
/// cap that it cannot reach: every degree of freedom left out is one the
/// solver does not carry.
struct ModelSubset {
  /// One flag per scene object: the movable objects to hold (empty: all).
  std::vector<bool> objects;
  /// One flag per scene object: whether a fixed object's caps are bodies on
  /// their springs, or static parts of their housing (empty: all move).
  std::vector<bool> moving_caps;
  bool pusher = true;
  bool gripper = true;
  bool holds(std::size_t object) const { return objects.empty() || objects[object]; }
  bool caps_move(std::size_t object) const { return moving_caps.empty() || moving_caps[object]; }
  bool operator<(const ModelSubset& o) const {
    return std::tie(objects, moving_caps, pusher, gripper) < std::tie(o.objects, o.moving_caps, o.pusher, o.gripper);
  }
};

/// The MJCF text of the scene and the arm, or of the subset of them.
/// @throw affmap::Error when the options do not validate
std::string scene_to_mjcf(const Scene& scene, const PhysicsOptions& options, const ModelSubset& subset = {});

}  // namespace affmap::robot::sim
