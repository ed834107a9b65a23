#pragma once
/// @file
/// Geometry of the scene as the experimenter sees it: where the table is
/// under a point, whether an object is pressed against a fixed one, and a
/// free place to put an object back. Bounding boxes of the parts, world frame.

#include <vector>

#include <Eigen/Core>

#include "robot/sim/internal/hash.h"
#include "robot/sim/scene.h"

namespace affmap::robot::sim::internal {

/// Height of the highest fixed surface under (x, y) that is not above
/// z_max + 5 mm; -inf when there is none.
float fixed_surface_below(const Scene& scene, const Eigen::Vector2f& xy, float z_max);

/// The highest top of any object (or cap) whose box comes within `radius`
/// of the vertical line through `xy`; -inf when none does. Metres.
float highest_top(const Scene& scene, const Eigen::Vector2f& xy, float radius);

/// Horizontal footprint radius of an object (mean half side of its box).
float footprint_radius(const SceneObject& object);

/// Whether a part of object i, its box grown horizontally by `margin`
/// (metres), penetrates a fixed part that is not below it (the panel, the
/// screen, a wall; not the table it stands on).
bool near_fixed(const Scene& scene, int i, float margin);

/// Whether object i's box overlaps another object's box (its own riders
/// and the surface it stands on excepted).
bool overlaps_any(const Scene& scene, int i);

/// A place for object i at a random free spot of the workspace, upright,
/// at a random yaw, standing on `surface` (its base at that height): not
/// overlapping another object and not within `margin` of a fixed one. The
/// object's pose in `scene` is left at the last place tried; false when
/// none of 200 draws was free.
bool free_place(Scene& scene, int i, float surface, float margin, Rng& rng);

}  // namespace affmap::robot::sim::internal
