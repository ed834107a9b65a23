#pragma once
/// @file
/// One rigid object of the simulated world: composed primitives with colours,
/// a pose on the table, and the affordances it really has (ground truth).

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
};

struct SceneObject {
  std::string name;
  /// Pose of the object's frame in the world (PR2 base frame: x forward,
  /// y left, z up, floor at z = 0; metres). The object's origin is the
  /// centre of its base.
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  std::vector<Part> parts;
  /// Fixed to the world (table, floor, panel, screen): never moves.
  bool fixed = false;
  /// Ground-truth affordances.
  bool pushable = false;
  bool liftable = false;
  /// Index of the object it rests on (-1: nothing, e.g. the floor). Objects
  /// resting on an object move with it (piles).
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
};

/// Bounding box of a shape posed by `pose` (the 8 transformed corners).
Eigen::AlignedBox3f transformed_box(const Shape& shape, const Eigen::Isometry3f& pose);

}  // namespace affmap::robot::sim
