#pragma once
/// @file
/// What the generator puts on the table, one group at a time: a single
/// object, or objects that stand on one another — nested bowls, a stack of
/// mugs, of bricks or of books, a plate or a tray with things on it, a small
/// thing on a larger flat one. Stacks are stable by construction: each
/// object stands wholly on the top of the one below (its centre of mass
/// over its support), smaller on larger.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "robot/sim/internal/hash.h"
#include "robot/sim/internal/palette.h"
#include "robot/sim/internal/thing.h"

namespace affmap::robot::sim::internal {

struct Member {
  Thing thing;
  /// Its base centre in the group's frame (z above the table top), metres.
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();
  /// Degrees, relative to the group's.
  float yaw = 0.0f;
  /// The member it stands on; -1: the table.
  int on = -1;
};

struct Group {
  std::string recipe;
  std::vector<Member> members;
  /// The group's yaw is drawn in centre ± spread (degrees).
  float yaw_centre = 0.0f;
  float yaw_spread = 180.0f;
  /// The box of the members in the group's frame.
  Eigen::AlignedBox3f box() const;
};

/// One kind of group, with its weight among the regular draws and how many
/// a scene may hold at most (nested bowls cost the most contacts).
struct Recipe {
  const char* name;
  double weight;
  int max_per_scene;
  Group (*draw)(Rng& rng, const Palette& palette);
};

/// The regular recipes (no held-out kind among them).
const std::vector<Recipe>& recipes();
/// A single object of a held-out kind.
Group held_out_single(Rng& rng, const Palette& palette);
/// A heavy object (a cast-iron pot, or a stone block, sometimes with a small thing on it).
Group heavy(Rng& rng, const Palette& palette);
/// A small single object (a brick, a cube, a can, a ball): what fills gaps.
Group small_single(Rng& rng, const Palette& palette);

}  // namespace affmap::robot::sim::internal
