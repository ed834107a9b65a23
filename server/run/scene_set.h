#pragma once
/// @file
/// The scenes of an experiment over many scenes (`affmap experiment
/// --scenes`): a range of a generated family (robot/sim/scene_generator.h)
/// or a folder of scene files.

#include <cstdint>
#include <string>
#include <vector>

namespace affmap::server {

struct SceneSource {
  /// The scene's folder name in the output: "<family>-<seed>", or the file's stem.
  std::string name;
  /// Generated: the family and seed; read: the file.
  std::string family;
  std::uint64_t seed = 0;
  std::string path;
};

/// "FAMILY:FROM-TO" (inclusive), "FAMILY:SEED", or a folder (its *.json,
/// in file-name order).
/// @throw affmap::Error naming the text: an unknown family, a range that is
///        empty, reversed or outside the family's seeds, a folder without
///        scene files
std::vector<SceneSource> parse_scene_set(const std::string& spec);

/// Writes the scene's file to `path` (generated, or the file copied as it
/// is) and checks it with the physics.
/// @throw affmap::Error when it cannot be generated, read, written, or is
///        not a valid scene (naming it)
void write_scene_file(const SceneSource& scene, const std::string& path);

}  // namespace affmap::server
