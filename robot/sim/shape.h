#pragma once
/// @file
/// The analytic primitives the simulated world is made of: boxes, cylinders,
/// spheres and capsules, each centred on the origin of its own frame.

#include <limits>
#include <string_view>

#include <Eigen/Core>

namespace affmap::robot::sim {

enum class ShapeKind { box, cylinder, sphere, capsule };
std::string_view to_string(ShapeKind kind);

/// A primitive in its local frame, metres. Box: centred, half extents
/// `half`. Cylinder: axis along local z, radius half.x(), half height
/// half.z(). Sphere: radius half.x(). Capsule: the points within radius
/// half.x() of the segment along local z of half length half.z() − half.x().
class Shape {
 public:
  static Shape box(const Eigen::Vector3f& size);
  static Shape cylinder(float radius, float height);
  static Shape sphere(float radius);
  /// A capsule of `radius` around a segment of `length` (end caps not counted).
  static Shape capsule(float radius, float length);

  ShapeKind kind() const { return kind_; }
  /// Half extents of the local axis-aligned bounding box.
  const Eigen::Vector3f& half_extents() const { return half_; }

  /// Smallest t > t_min with origin + t·direction on the surface (direction
  /// need not be unit: t is in units of |direction|); +inf when missed.
  float intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                  float t_min) const;
  /// Outward unit normal at a point on (or near) the surface.
  Eigen::Vector3f normal_at(const Eigen::Vector3f& p) const;
  /// Signed distance, metres: negative inside.
  float signed_distance(const Eigen::Vector3f& p) const;

  static constexpr float kMiss = std::numeric_limits<float>::infinity();

 private:
  Shape(ShapeKind kind, const Eigen::Vector3f& half) : kind_(kind), half_(half) {}
  ShapeKind kind_;
  Eigen::Vector3f half_;
};

}  // namespace affmap::robot::sim
