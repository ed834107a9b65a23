#pragma once
/// @file
/// Where the groups go: a free place on the table for each, inside the arms'
/// region, clear of the panel, the screen and the strips before them, and
/// apart from every other group by a gap. Boxes are the world xy boxes of
/// each member's turned object box: what the scene file's overlap check
/// (Scene::check_no_overlap) sees, or more.

#include <vector>

#include <Eigen/Geometry>

#include "robot/sim/internal/fixtures.h"
#include "robot/sim/internal/groups.h"

namespace affmap::robot::sim::internal {

/// A group where it was put: its origin on the table top and its yaw.
struct PlacedGroup {
  Group group;
  Eigen::Vector2f xy = Eigen::Vector2f::Zero();
  float yaw = 0.0f;
  /// Its number of objects.
  std::size_t size() const { return group.members.size(); }
  /// World base position and yaw (degrees) of member i.
  Eigen::Vector3f position(std::size_t i) const;
  float member_yaw(std::size_t i) const;
};

/// Objects at least this tall keep out of the caps' and the screen's line of
/// sight, metres (smaller ones before the panel do not reach it: the camera
/// looks down on the caps at 40°).
constexpr float kTall = 0.14f;

class Layout {
 public:
  /// @param gap the least distance between two groups' boxes, metres
  Layout(const Fixtures& fixtures, float gap) : fixtures_(fixtures), gap_(gap) {}

  /// Tries `tries` random places and yaws for `group`; returns whether one
  /// was free (then the group is taken into the layout).
  bool place(Group group, Rng& rng, int tries = 60);

  const std::vector<PlacedGroup>& groups() const { return groups_; }
  std::vector<PlacedGroup>& groups() { return groups_; }
  /// Objects placed so far.
  std::size_t objects() const;

 private:
  /// The members' world xy boxes at (xy, yaw), or empty when one is out of bounds.
  bool free_at(const Group& group, const Eigen::Vector2f& xy, float yaw, std::vector<Eigen::AlignedBox2f>* boxes) const;

  const Fixtures& fixtures_;
  float gap_;
  std::vector<PlacedGroup> groups_;
  std::vector<Eigen::AlignedBox2f> taken_;
};

}  // namespace affmap::robot::sim::internal
