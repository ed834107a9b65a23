#pragma once
/// @file
/// The files a client may make the server read. A run config that comes in
/// over the API may name a scene file (robot.sim.scene) or a folder of
/// recorded clouds (robot.replay.dir); each must lie under one of the data
/// roots the server was started with (`affmap serve --data DIR`, by default
/// the project's configs/ and the store's folder), after symbolic links and
/// ".." are resolved. Anything else is refused without being read, and the
/// answer is the same whether or not it exists, so that it says nothing about
/// the machine's files. The command line keeps reading any path its user
/// gives.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace affmap::server::live {

/// The roots used when none is given: configs/ of the source tree, the
/// scenes folder (configs/scenes, or $AFFMAP_SCENES when set) and the folder
/// of the store at `db_path`.
std::vector<std::filesystem::path> default_data_roots(const std::string& db_path);

/// Each root made absolute and resolved (symbolic links, "..").
/// @throw affmap::Error naming a root that is not an existing folder
std::vector<std::filesystem::path> resolved_data_roots(const std::vector<std::filesystem::path>& roots);

/// Checks every path `config` names (the client's part of a run config, as
/// POST /api/runs gives it) and replaces each by its resolved absolute path,
/// so that what was checked is what the run reads. A scene given by name
/// (no '/', no ".json") comes from the scenes folder and is left as it is.
/// A relative path is taken from the server's working folder.
/// @param roots as resolved_data_roots() returns them
/// @throw CommandError invalid_field naming the field ("config.robot.sim.scene")
///        and the roots, when a path lies outside them
void confine_client_paths(nlohmann::json& config, const std::vector<std::filesystem::path>& roots);

}  // namespace affmap::server::live
