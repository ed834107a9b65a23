#pragma once
/// @file
/// One object of a generated scene as the generator composes it: its parts
/// as the scene file writes them (format in scene_json.h), its material, and
/// the boxes placement needs. Object frame: origin at the centre of the
/// base, z up, metres; rotations in degrees (roll, pitch, yaw as in the
/// scene file). Every number is rounded as the file writes it (0.1 mm, 0.1°,
/// 1 g), and the boxes are those of the rounded parts.

#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "engine/core/image.h"
#include "robot/sim/scene_object.h"

namespace affmap::robot::sim::internal {

/// Key order as written (the scene file reads any order).
using Json = nlohmann::ordered_json;

/// How a part looks and whether the physics feels it.
struct Look {
  core::Rgb colour;
  Texture texture = Texture::none;
  bool collides = true;
  bool visible = true;
  PartRole role = PartRole::body;
};
/// Seen, not simulated (a stud, a wheel, a label).
inline Look seen_only(Look look) {
  look.collides = false;
  return look;
}
/// Simulated, not seen (a collision proxy).
inline Look felt_only(Look look) {
  look.visible = false;
  return look;
}

/// A flat surface on top of an object where smaller ones may stand: a
/// rectangle of the object's frame at height z.
struct Top {
  Eigen::AlignedBox2f area;
  float z = 0.0f;
};

/// Rounds to the file's precision: 0.1 mm (metres) and 0.1° (degrees).
double metres(double v);
double degrees(double v);

class Thing {
 public:
  /// @param kind the catalogue's name of what it is (names the object: kind_1, kind_2…)
  explicit Thing(std::string kind, bool held_out = false) : kind_(std::move(kind)), held_out_(held_out) {}

  void box(const Eigen::Vector3f& size, const Eigen::Vector3f& at, const Look& look,
           const Eigen::Vector3f& rpy = Eigen::Vector3f::Zero());
  /// Axis along the part's z (before `rpy`).
  void cylinder(float radius, float height, const Eigen::Vector3f& at, const Look& look,
                const Eigen::Vector3f& rpy = Eigen::Vector3f::Zero());
  void sphere(float radius, const Eigen::Vector3f& at, const Look& look);
  /// `length` of the segment along the part's z, end caps not counted.
  void capsule(float radius, float length, const Eigen::Vector3f& at, const Look& look,
               const Eigen::Vector3f& rpy = Eigen::Vector3f::Zero());
  /// An open vessel standing at the origin (scene_json.h's "bowl").
  void bowl(float rim, float height, float base, float wall, const Look& look);

  /// A fixed object (table, panel, screen): no material.
  void fix() { fixed_ = true; }
  /// kg; the physics spreads it over the parts' volume.
  void mass(double kg);
  void density(double kg_per_m3);
  void friction(double mu);
  void restitution(double e);

  const std::string& kind() const { return kind_; }
  bool held_out() const { return held_out_; }
  bool fixed() const { return fixed_; }
  /// The box of every part (seen or felt) in the object's frame.
  const Eigen::AlignedBox3f& box() const { return box_; }
  /// The box of the colliding parts.
  const Eigen::AlignedBox3f& felt_box() const { return felt_; }
  /// "mass"/"density", "friction", "restitution" in the file's order.
  const Json& material() const { return material_; }
  const Json& parts() const { return parts_; }

  /// Where smaller objects may stand on it, if anywhere.
  std::optional<Top> top;

 private:
  /// Appends the part's JSON; returns its (rounded) pose in the object's frame.
  Eigen::Isometry3f add(Json part, const Eigen::Vector3f& at, const Eigen::Vector3f& rpy, const Look& look);
  void extend(const Eigen::AlignedBox3f& box, const Look& look);

  std::string kind_;
  bool held_out_ = false;
  bool fixed_ = false;
  Eigen::AlignedBox3f box_;
  Eigen::AlignedBox3f felt_;
  Json material_ = Json::object();
  Json parts_ = Json::array();
};

/// The rotation of the scene file's [roll, pitch, yaw], degrees.
Eigen::Matrix3f rotation_deg(const Eigen::Vector3f& rpy);

/// A thing where the scene puts it: one object entry of the scene file.
struct Placed {
  std::string name;
  Thing thing;
  /// World position of its base centre, metres, and yaw, degrees (rounded
  /// as the file writes them).
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  float yaw = 0.0f;
  /// What it stands on (a movable object's "on"); empty for fixed objects.
  std::string on;

  Placed(std::string name_, Thing thing_, const Eigen::Vector3f& position_, float yaw_, std::string on_ = {});
  /// Its parts' box in the world frame (the box of the rotated object box).
  Eigen::AlignedBox3f world_box() const;
  /// Its world pose.
  Eigen::Isometry3f pose() const;
};

/// The world xy box of a local box turned by `yaw` (degrees) about z and
/// moved to `position`.
Eigen::AlignedBox2f footprint(const Eigen::AlignedBox3f& local, const Eigen::Vector2f& position, float yaw);

}  // namespace affmap::robot::sim::internal
