#pragma once
/// @file
/// Scenes from JSON (configs/scenes/*.json). Format:
///
///     {"name": "kitchen",
///      "screen": {"idle": [r,g,b], "active": [r,g,b], "active_seconds": 5},
///      "workspace": {"min": [x,y], "max": [x,y]},
///      "reset": "random_free" | "leave",
///      "objects": [{"name": "cube_1", "position": [x,y,z], "yaw": deg,
///                   "fixed": false,
///                   "mass": kg | "density": kg/m³ (default 600),
///                   "friction": μ (0.5), "restitution": e (0.2),
///                   "on": "other object" (optional; default: what is below),
///                   "parts": [{"shape": "box", "size": [x,y,z],
///                              | "shape": "cylinder", "radius": r, "height": h,
///                              | "shape": "sphere", "radius": r,
///                              | "shape": "capsule", "radius": r, "length": l (along z),
///                              | "shape": "bowl", "radius": rim r, "height": h,
///                                "base_radius": r (0.6 rim), "wall": t (0.005),
///                                "segments": n (12),
///                              "position": [x,y,z], "rotation": [roll,pitch,yaw] (deg),
///                              "colour": [r,g,b], "texture": "none"|"wood"|"speckle",
///                              "role": "body"|"cap"|"status",
///                              "collides": true, "visible": true}]}]}
///
/// A bowl is not a primitive: it is read as its floor (a disc) and its
/// slanted walls (boxes), so that bowls nest and hold things. Caps and
/// status rectangles belong to fixed objects. What an object affords is not
/// in the file: it is what the physics does (MuJoCo, see world.h).
///
/// World frame: x forward from the robot, y left, z up, floor at 0, metres.
/// An object's position is the centre of its base; part positions are in
/// the object's frame. Rotations: roll about x, then pitch about y, then yaw
/// about z.

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "robot/sim/scene.h"

namespace affmap::robot::sim {

/// @throw affmap::Error on an unknown key, a missing field, a wrong type, a
///        non-positive size, an unknown shape/texture/role, an unknown
///        "on", an object resting on nothing, or overlapping objects; the
///        message names the object, the part and the field
Scene scene_from_json(const nlohmann::json& json);

/// Reads and parses a scene file.
/// @throw affmap::Error when the file cannot be read or parsed (naming the path)
Scene load_scene(const std::string& path);

/// The default scene's path: configs/scenes/<name>.json under the source tree
/// (AFFMAP_SOURCE_DIR at build time) or the AFFMAP_SCENES directory when set.
std::string scene_path(const std::string& name);

/// Whether a scene as a config or command line names it is a path to a file
/// (it holds a '/' or ends in ".json") rather than a name from the scenes
/// folder.
bool is_scene_file(const std::string& scene);
/// The file a scene name or path stands for: scene_path(name) for a name,
/// the path itself otherwise.
std::string scene_file(const std::string& scene);

}  // namespace affmap::robot::sim
