#include "server/live/client_paths.h"

#include <algorithm>
#include <system_error>

#include "engine/core/error.h"
#include "robot/sim/scene_json.h"
#include "server/live/command_error.h"

namespace affmap::server::live {
namespace {

namespace fs = std::filesystem;

/// Absolute, with links and ".." resolved as far as the path exists.
fs::path resolved(const fs::path& path) {
  std::error_code ec;
  fs::path out = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) out = fs::absolute(path).lexically_normal();
  return out;
}

bool lies_under(const fs::path& path, const fs::path& root) {
  auto p = path.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++p) {
    if (r->empty()) continue;  // the empty last part of "dir/"
    if (p == path.end() || *p != *r) return false;
  }
  return true;
}

std::string listed(const std::vector<fs::path>& roots) {
  std::string out;
  for (const fs::path& r : roots) out += (out.empty() ? "" : ", ") + r.string();
  return out;
}

/// The string at config[a][b], or nullptr.
nlohmann::json* string_at(nlohmann::json& config, const char* a, const char* b, const char* c) {
  nlohmann::json* at = &config;
  for (const char* key : {a, b, c}) {
    if (!at->is_object()) return nullptr;
    const auto it = at->find(key);
    if (it == at->end()) return nullptr;
    at = &*it;
  }
  return at->is_string() ? at : nullptr;
}

void confine(nlohmann::json& value, const std::string& field, const std::vector<fs::path>& roots) {
  const std::string given = value.get<std::string>();
  if (given.empty() || given.find('\0') != std::string::npos) {
    throw invalid_field(field, "must be a path to a file or folder under " + listed(roots));
  }
  const fs::path path = resolved(given);
  const bool allowed = std::any_of(roots.begin(), roots.end(),
                                   [&](const fs::path& root) { return lies_under(path, root); });
  if (!allowed) {
    throw invalid_field(field, "\"" + given + "\" is outside the folders this server reads for its clients (" +
                                   listed(roots) +
                                   "): name a file under one of them, or start the server with --data DIR");
  }
  value = path.string();
}

}  // namespace

std::vector<fs::path> default_data_roots(const std::string& db_path) {
  std::vector<fs::path> roots;
  for (const fs::path& folder : {fs::path(AFFMAP_SOURCE_DIR) / "configs",
                                 fs::path(robot::sim::scene_path("x")).parent_path(),
                                 fs::absolute(db_path).parent_path()}) {
    std::error_code ec;
    if (fs::is_directory(folder, ec)) roots.push_back(folder);
  }
  return roots;
}

std::vector<fs::path> resolved_data_roots(const std::vector<fs::path>& roots) {
  std::vector<fs::path> out;
  for (const fs::path& root : roots) {
    std::error_code ec;
    if (!fs::is_directory(root, ec)) {
      throw Error("data root " + root.string() + " is not a folder (--data DIR names a folder clients may read from)");
    }
    out.push_back(resolved(root));
  }
  // A root under another adds nothing (configs/scenes under configs/).
  std::vector<fs::path> kept;
  for (std::size_t i = 0; i < out.size(); ++i) {
    bool inside = false;
    for (std::size_t j = 0; j < out.size() && !inside; ++j) {
      inside = j != i && lies_under(out[i], out[j]) && (out[i] != out[j] || j < i);
    }
    if (!inside) kept.push_back(out[i]);
  }
  return kept;
}

void confine_client_paths(nlohmann::json& config, const std::vector<fs::path>& roots) {
  if (nlohmann::json* scene = string_at(config, "robot", "sim", "scene")) {
    if (robot::sim::is_scene_file(scene->get<std::string>())) confine(*scene, "config.robot.sim.scene", roots);
  }
  if (nlohmann::json* dir = string_at(config, "robot", "replay", "dir")) {
    confine(*dir, "config.robot.replay.dir", roots);
  }
}

}  // namespace affmap::server::live
