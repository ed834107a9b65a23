#pragma once
/// @file
/// One rigid object of the simulated world: composed primitives with colours,
/// a pose on the table and its physical parameters. What it affords is not
/// declared: it is what the physics does when the robot acts on it.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "engine/core/image.h"
#include "robot/sim/shape.h"

namespace affmap::robot::sim {

/// Surface pattern modulating a part's colour (a little texture for the
/// colour histograms and for VCCS to find edges in).
enum class Texture { none, wood, speckle };
std::string_view to_string(Texture texture);

/// What a part does. `cap`: the coloured cap of a push-button (pressing it
/// activates the screen). `status`: the screen's status rectangle (drawn red
/// when idle, green when a button was pressed recently).
enum class PartRole { body, cap, status };
std::string_view to_string(PartRole role);

struct Part {
  Shape shape = Shape::box(Eigen::Vector3f::Constant(0.01f));
  /// Pose of the shape's frame in the object's frame.
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  core::Rgb colour;
  Texture texture = Texture::none;
  PartRole role = PartRole::body;
  /// Whether the part takes part in contacts. Small decorative parts (the
  /// studs of a toy brick, a chimney) may leave it false: they are seen by
  /// the camera but cost contact computations for nothing.
  bool collides = true;
  /// Whether the camera sees it. An invisible part is a collision proxy: the
  /// capsules along a bowl's walls, which the physics uses instead of the
  /// seen walls (a capsule meets a capsule at one point, two boxes at eight).
  bool visible = true;
};

/// What the physics needs to know of a movable object. Defaults: a
/// hard-plastic or wooden toy on a wooden table.
struct Material {
  /// Mass, kg; 0 means density × the volume of the colliding parts.
  double mass = 0.0;
  /// Density, kg/m³, used when mass is 0 (600: pine or a hollow plastic
  /// toy; ceramic 2000–2400, cast iron 7200). Range (0, 20000].
  double density = 600.0;
  /// Coulomb sliding friction coefficient against the table and other
  /// objects (a contact takes the larger of its two geoms'). Range (0, 2].
  double friction = 0.5;
  /// Coefficient of restitution of a bounce, [0, 0.9]: 0 is a dead stop.
  double restitution = 0.2;
};

struct SceneObject {
  std::string name;
  /// Pose of the object's frame in the world (PR2 base frame: x forward,
  /// y left, z up, floor at z = 0; metres). The object's origin is the
  /// centre of its base.
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  std::vector<Part> parts;
  /// Fixed to the world (table, floor, panel, screen): static geometry that
  /// never moves (but its button caps do).
  bool fixed = false;
  Material material;
  /// Index of the object it rests on in the scene file (-1: nothing, e.g.
  /// the floor): what the file's validation allows it to overlap. Where it
  /// rests after that is the physics' business.
  int support = -1;

  /// World pose of part i.
  Eigen::Isometry3f part_pose(std::size_t i) const { return pose * parts[i].pose; }
  /// Bounding box of the parts in the object's frame.
  Eigen::AlignedBox3f local_box() const;
  /// Bounding box of the parts in the world frame.
  Eigen::AlignedBox3f world_box() const;
  /// World bounding box of part i.
  Eigen::AlignedBox3f part_world_box(std::size_t i) const;
  /// Signed distance from a world point to the nearest part, metres; sets
  /// *part_index to that part when given.
  float signed_distance(const Eigen::Vector3f& world, std::size_t* part_index = nullptr) const;
  /// Whether any part is a button cap.
  bool has_cap() const;
  /// Whether what the camera sees of it is the same after a turn about its
  /// vertical axis: every visible part a cylinder, sphere or capsule on that
  /// axis, or one of six or more alike at one height and distance from it
  /// (a bowl's walls), or a square plate on the axis inside such walls. A
  /// can, a ball, a bowl; not a mug (its handle) or a box.
  bool round_about_vertical() const;
};

/// Bounding box of a shape posed by `pose` (the 8 transformed corners).
Eigen::AlignedBox3f transformed_box(const Shape& shape, const Eigen::Isometry3f& pose);

}  // namespace affmap::robot::sim
