#pragma once
/// @file
/// The fixed part of a generated scene: the floor, the table (size, finish,
/// legs), and the button panel and the screen at places along the back or
/// the sides of the table, facing the robot. World frame (PR2 base: x
/// forward, y left, z up, metres); the table top is at z = 0.72.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "robot/sim/internal/hash.h"
#include "robot/sim/internal/thing.h"

namespace affmap::robot::sim::internal {

/// Height of the table top, metres.
constexpr float kTableTop = 0.72f;

struct Fixtures {
  /// floor, table, and (with a panel) button_panel and screen.
  std::vector<Placed> objects;
  /// Where movable objects may stand: the arms' reach on the table (x
  /// 0.43–0.71 m, |y| ≤ 0.55 m at most), world xy.
  Eigen::AlignedBox2f region;
  /// World xy boxes no movable object may enter: the panel and the screen
  /// with a margin, and the strip before each cap that a press travels.
  std::vector<Eigen::AlignedBox2f> keep_out;
  /// More of them for tall objects: the caps' and the screen's line of sight.
  std::vector<Eigen::AlignedBox2f> keep_out_tall;
  /// The table's colour and the panel's (board, housings, caps), for objects to imitate.
  core::Rgb table_colour;
  std::vector<core::Rgb> panel_colours;
  /// "back left", "back centre", "back right", "left side" or "right side"
  /// (empty without a panel).
  std::string panel_place, screen_place;
  int caps = 0;
};

/// Draws the table and floor, and, when `with_panel`, a panel of 2–6 caps
/// (discs, squares, oblongs of varied colours in white housings, in one or
/// two rows) and a screen (dark bezel, red status rectangle, on a stand).
Fixtures draw_fixtures(Rng& rng, bool with_panel);

}  // namespace affmap::robot::sim::internal
