#pragma once
/// @file
/// The ground truth of push: what the robot's push can do, not what the
/// object is made of. A point affords push when the push primitive applied
/// at it, into the surface there (Physics::push), moves the object the point
/// lies on in the scene as it is now, by at least 2 cm at some point of the
/// object (a stroke stopped after a few millimetres by a chain of objects
/// moves nothing anyone can see). A movable object that earlier pushes
/// pressed against the button panel or the screen does not afford push on
/// the faces whose stroke drives it further into them, though it still does
/// on a face whose stroke runs along or away from the obstacle.
///
/// Reach is not part of it: a point the arms cannot reach says nothing about
/// the object (the explorer never acts there), so the strokes are simulated
/// with an unbounded reach.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "robot/sim/physics.h"
#include "robot/sim/scene.h"

namespace affmap::robot::sim {

/// A world point (metres) on part `part` of object `object` (-1: on nothing).
struct SurfacePoint {
  int object = -1;
  std::size_t part = 0;
  Eigen::Vector3f world = Eigen::Vector3f::Zero();
};

class PushTruth {
 public:
  /// @throw affmap::Error when the options do not validate
  explicit PushTruth(const PhysicsOptions& options);

  /// One value per point: 1 when a push there moves its object. Points that
  /// share an object, a kind of face (top or side, as the push tells them
  /// apart) and a stroke direction within the same 15° are decided together
  /// by a simulated push at the point of theirs nearest to their mean — and
  /// when it moves nothing, at the two farthest from it and each other: they
  /// afford push when one of these does — on a copy of the scene: `scene`
  /// is not changed, and no generator of the robot is drawn from.
  std::vector<std::uint8_t> evaluate(const Scene& scene, const std::vector<SurfacePoint>& points) const;

 private:
  Physics physics_;
};

}  // namespace affmap::robot::sim
