#pragma once
/// @file
/// Procedural table scenes in families, valid by construction and checked
/// by the physics. A generated scene is a pure function of (family, seed):
/// the same call gives the same scene file, byte for byte (same build).
///
/// A scene: a floor and a table (size, colour, texture, legs); a button
/// panel of 2–6 caps and a screen at places along the back or the sides of
/// the table, facing the robot; 6–20 movable objects (sparse to dense) from
/// the catalogue (internal/catalogue.h): boxes, cubes, tall boxes, cans,
/// balls, bowls and nested bowls, mugs and mug stacks, plates and trays
/// with things on them, toy cars, locomotives, bricks and brick stacks,
/// books and book stacks, coasters, and heavy objects the arm cannot move
/// (a cast-iron pot, a stone block: 6 kg and more). Colours come from a
/// wide palette, a quarter of them close to the table's or the panel's.
/// Objects stand in the arms' reach (x 0.43–0.71 m, |y| ≤ 0.55 m), apart,
/// each seen by the robot's Kinect; stacks stand smaller on larger.
///
/// A draw the physics refuses (World: interpenetration, or something that
/// does not rest where it is put), whose caps or status display the camera
/// does not see, or with too few objects left once those it cannot see are
/// taken out, is redrawn from the next seed derived from (family, seed);
/// at most kMaxRedraws times.
///
/// Families (a fixed split, as the articulated-object papers do):
///  - `tuning`: seeds 1–999; use 1–100 for any choice of a preset or a parameter;
///  - `eval`: seeds 1000 and above; the same kinds of objects as tuning;
///  - `novel`: seeds 1000 and above; also 2–4 objects of kinds held out of
///    tuning and eval (bottle, dumbbell, toy_duck, teapot, l_bracket);
///  - `tuning-pushlift`, `eval-pushlift`, `novel-pushlift`: the same, for
///    push and lift only: a third of their scenes have no panel and no screen.
/// Every scene of tuning, eval and novel has the panel and the screen.

#include <cstdint>
#include <string>
#include <vector>

#include "robot/sim/scene.h"

namespace affmap::robot::sim {

struct SceneFamily {
  std::string name;
  /// One line for `affmap sim generate --help`.
  std::string purpose;
  std::uint64_t first_seed = 1;
  std::uint64_t last_seed = 999;
  /// Fraction of its scenes that have the button panel and the screen.
  double panel_fraction = 1.0;
  /// Objects of held-out kinds per scene (0 outside the novel families).
  int held_out_min = 0;
  int held_out_max = 0;
};

/// The families, in the order above.
const std::vector<SceneFamily>& scene_families();
/// @throw affmap::Error listing the families when there is none of that name
const SceneFamily& scene_family(const std::string& name);

/// Every kind of the catalogue, and those held out of tuning and eval.
std::vector<std::string> object_kinds();
std::vector<std::string> held_out_kinds();

/// A movable object of a generated scene.
struct GeneratedObject {
  std::string name;
  std::string kind;
  bool held_out = false;
};

struct GeneratedScene {
  std::string family;
  std::uint64_t seed = 0;
  /// "<family>-<seed>", the scene's "name".
  std::string name;
  /// The scene file (scene_json.h's format).
  std::string text;
  Scene scene;
  /// The movable objects, in the file's order.
  std::vector<GeneratedObject> objects;
  /// Where the panel and the screen stand ("back left", "right side"…;
  /// empty without them) and the panel's caps.
  std::string panel_place, screen_place;
  int caps = 0;
  /// Draws refused before this one, and why each was.
  int redraws = 0;
  std::vector<std::string> refusals;
};

/// Redraws allowed after the first draw.
constexpr int kMaxRedraws = 12;

/// @throw affmap::Error when the family is unknown, the seed is outside its
///        range (naming both), or no draw was valid (with the last reason)
GeneratedScene generate_scene(const std::string& family, std::uint64_t seed);

/// "<family>-<seed>".
std::string generated_scene_name(const std::string& family, std::uint64_t seed);

}  // namespace affmap::robot::sim
