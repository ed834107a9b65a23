#pragma once
/// @file
/// The colours of generated scenes: a wide palette for objects, tables and
/// floors, and draws of colours close to the table's or to the panel's
/// (objects the learner could mistake for the table or a button).

#include <vector>

#include "engine/core/image.h"
#include "robot/sim/internal/hash.h"
#include "robot/sim/scene_object.h"

namespace affmap::robot::sim::internal {

/// A surface's colour and texture.
struct Finish {
  core::Rgb colour;
  Texture texture = Texture::none;
};

/// Some 36 colours over the hue circle, light to dark, saturated to grey.
const std::vector<core::Rgb>& object_colours();
/// Woods (light pine to walnut), for wooden toys and tables.
const std::vector<core::Rgb>& wood_colours();
/// Saturated toy colours (bricks, cars, button caps).
const std::vector<core::Rgb>& toy_colours();

/// A table top: wood, painted, laminate or stone-like.
Finish draw_table_finish(Rng& rng);
/// A floor: tiles, carpet, wood or concrete.
Finish draw_floor_finish(Rng& rng);

/// The colours of one scene that objects may imitate.
class Palette {
 public:
  Palette(core::Rgb table, std::vector<core::Rgb> panel) : table_(table), panel_(std::move(panel)) {}
  /// An object's colour: 15 % close to the table's, 10 % close to one of the
  /// panel's (board, housings, caps; none without a panel), else one of
  /// `colours` moved by up to ±12 on each channel.
  core::Rgb draw(Rng& rng, const std::vector<core::Rgb>& colours) const;
  core::Rgb draw(Rng& rng) const { return draw(rng, object_colours()); }
  core::Rgb table() const { return table_; }

 private:
  core::Rgb table_;
  std::vector<core::Rgb> panel_;
};

}  // namespace affmap::robot::sim::internal
