#pragma once
/// @file
/// A scene checked by the physics (`affmap sim check`): World builds and
/// settles it, and this says what it holds and how far things went.

#include <cstddef>
#include <string>

#include "robot/sim/physics_options.h"
#include "robot/sim/scene.h"

namespace affmap::robot::sim {

struct SceneCheck {
  std::size_t objects = 0, movable = 0, parts = 0, colliding_parts = 0;
  /// The movable object that moved most while the scene settled (empty
  /// without one), how far (metres) and how much it turned (degrees).
  std::string most_moved;
  double moved = 0.0;
  double turned = 0.0;
};

/// Builds the scene's World, which validates it (world.h).
/// @throw affmap::Error as World does: objects interpenetrate, or one does
///        not rest where the scene puts it (naming it)
SceneCheck check_scene(const Scene& scene, const PhysicsOptions& options = {});

}  // namespace affmap::robot::sim
