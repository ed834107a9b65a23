#pragma once
/// @file
/// The simple rigid-body rules behind the primitives: sweeping the
/// fingertip, sliding an object with what rests on it, blocking by fixed
/// objects, knocking neighbours, dropping what lost its support and putting
/// back what left the workspace.

#include <vector>

#include <Eigen/Core>

#include "robot/sim/internal/hash.h"
#include "robot/sim/scene.h"

namespace affmap::robot::sim::internal {

struct Contact {
  int object = -1;        // -1: the path touched nothing
  std::size_t part = 0;
  float distance = 0.0f;  // along the path from its start, metres
  Eigen::Vector3f point = Eigen::Vector3f::Zero();  // tip centre at contact
};

/// First object a sphere of `radius` touches moving from a to b (2 mm steps).
/// Objects in `ignore` are not considered.
Contact sweep(const Scene& scene, const Eigen::Vector3f& a, const Eigen::Vector3f& b, float radius,
              const std::vector<int>& ignore = {});

/// Height of the highest fixed surface under (x, y) that is not above
/// z_max + 5 mm; -inf when there is none.
float fixed_surface_below(const Scene& scene, const Eigen::Vector2f& xy, float z_max);

/// Horizontal footprint radius of an object (mean half side of its box).
float footprint_radius(const SceneObject& object);

/// Slides object i and what rests on it by `delta` (world xy) while turning
/// it by `yaw` (radians) about its base centre, in 4 mm steps. It stops
/// before a fixed object's part is penetrated; a movable object in the way
/// is knocked along with the rest of the motion (recursively, `knock_depth`
/// objects deep; at depth 0 it stops the motion like a fixed one). Returns
/// the fraction of the motion done.
float slide(Scene& scene, int i, const Eigen::Vector2f& delta, float yaw, int knock_depth = 3);

/// Tips object i over by 90° about the horizontal axis normal to
/// `direction` (its riders fall with it).
void topple(Scene& scene, int i, const Eigen::Vector2f& direction);

/// Objects that lost their support fall onto what is below, until none falls.
void drop_unsupported(Scene& scene);

/// The experimenter's reset: objects that fell or left the workspace, and
/// those left pressed against a fixed object that stands on the table
/// (within 6 mm of it: a push stopped there), are put back by the scene's
/// reset policy. Appends the indices of objects put back to *reset.
void put_back_strays(Scene& scene, Rng& rng, std::vector<int>* reset);

}  // namespace affmap::robot::sim::internal
