#pragma once
/// @file
/// The catalogue of object kinds the scene generator draws from, each built
/// of primitives with plausible sizes, masses and frictions. Regular kinds
/// appear in every family; held-out kinds only in the `novel` families (see
/// scene_generator.h), so that a learner tuned and evaluated on the regular
/// ones can be tested on kinds it has never seen.

#include <string>
#include <vector>

#include "robot/sim/internal/hash.h"
#include "robot/sim/internal/palette.h"
#include "robot/sim/internal/thing.h"

namespace affmap::robot::sim::internal {

struct Kind {
  const char* name;
  bool held_out;
  Thing (*make)(Rng& rng, const Palette& palette);
};

/// Every kind, the regular ones first.
const std::vector<Kind>& catalogue();
/// A kind by name.
/// @throw affmap::Error naming the kinds when there is none of that name
const Kind& kind(const std::string& name);

/// Objects that stand apart (a heavy pot, a stone block) are kinds like the
/// others; these are the parametrised builders that stacks and nests need.
struct BowlSpec {
  float rim = 0.075f, height = 0.05f, base = 0.045f, wall = 0.005f;
  core::Rgb colour;
  double mass = 0.25, friction = 0.6;
};
BowlSpec draw_bowl(Rng& rng, const Palette& palette);
Thing build_bowl(const BowlSpec& spec);

struct MugSpec {
  float radius = 0.04f, height = 0.095f;
  core::Rgb colour;
  double mass = 0.33, friction = 0.6;
};
MugSpec draw_mug(Rng& rng, const Palette& palette);
Thing build_mug(const MugSpec& spec);

struct BrickSpec {
  int studs = 4;  ///< along x (two rows along y)
  float height = 0.0192f;
  core::Rgb colour;
};
/// Stud pitch of the bricks, metres.
constexpr float kStudPitch = 0.016f;
BrickSpec draw_brick(Rng& rng, const Palette& palette);
Thing build_brick(const BrickSpec& spec);

struct BookSpec {
  Eigen::Vector3f size{0.18f, 0.13f, 0.025f};
  core::Rgb cover, pages;
  double density = 700, friction = 0.5;
};
BookSpec draw_book(Rng& rng, const Palette& palette);
Thing build_book(const BookSpec& spec);

// The kinds (each draws its own sizes, colours and material).
Thing cube(Rng& rng, const Palette& palette);
Thing flat_box(Rng& rng, const Palette& palette);
Thing tall_box(Rng& rng, const Palette& palette);
Thing can(Rng& rng, const Palette& palette);
Thing ball(Rng& rng, const Palette& palette);
Thing bowl(Rng& rng, const Palette& palette);
Thing mug(Rng& rng, const Palette& palette);
Thing plate(Rng& rng, const Palette& palette);
Thing brick(Rng& rng, const Palette& palette);
Thing toy_car(Rng& rng, const Palette& palette);
Thing locomotive(Rng& rng, const Palette& palette);
Thing book(Rng& rng, const Palette& palette);
Thing coaster(Rng& rng, const Palette& palette);
Thing tray(Rng& rng, const Palette& palette);
Thing cast_iron_pot(Rng& rng, const Palette& palette);
Thing stone_block(Rng& rng, const Palette& palette);
// Held out (held_out_kinds.cpp).
Thing bottle(Rng& rng, const Palette& palette);
Thing dumbbell(Rng& rng, const Palette& palette);
Thing toy_duck(Rng& rng, const Palette& palette);
Thing teapot(Rng& rng, const Palette& palette);
Thing l_bracket(Rng& rng, const Palette& palette);

/// The top of a thing's colliding parts, inset by `inset` on each side.
Top flat_top(const Thing& thing, float inset);

}  // namespace affmap::robot::sim::internal
