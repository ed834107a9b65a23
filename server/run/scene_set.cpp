#include "server/run/scene_set.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/error.h"
#include "robot/sim/scene_check.h"
#include "robot/sim/scene_generator.h"
#include "robot/sim/scene_json.h"

namespace affmap::server {
namespace {

namespace fs = std::filesystem;

std::uint64_t seed_of(const std::string& text, const std::string& spec) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 12) {
    throw Error("--scenes " + spec + ": \"" + text + "\" is not a seed (FAMILY:FROM-TO, e.g. eval:1000-1019)");
  }
  return std::stoull(text);
}

std::vector<SceneSource> family_range(const std::string& spec) {
  const std::size_t colon = spec.find(':');
  const std::string family = spec.substr(0, colon), range = spec.substr(colon + 1);
  const robot::sim::SceneFamily& f = robot::sim::scene_family(family);
  const std::size_t dash = range.find('-');
  const std::uint64_t from = seed_of(range.substr(0, dash), spec);
  const std::uint64_t to = dash == std::string::npos ? from : seed_of(range.substr(dash + 1), spec);
  if (to < from) throw Error("--scenes " + spec + ": the range ends before it starts");
  if (from < f.first_seed || to > f.last_seed) {
    throw Error("--scenes " + spec + ": family " + f.name + " takes seeds " + std::to_string(f.first_seed) + " to " +
                std::to_string(f.last_seed));
  }
  if (to - from >= 10000) throw Error("--scenes " + spec + ": more than 10000 scenes");
  std::vector<SceneSource> out;
  for (std::uint64_t s = from; s <= to; ++s) {
    out.push_back({robot::sim::generated_scene_name(f.name, s), f.name, s, ""});
  }
  return out;
}

std::vector<SceneSource> folder(const std::string& spec) {
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(spec)) {
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw Error("--scenes " + spec + ": the folder holds no scene file (*.json)");
  std::vector<SceneSource> out;
  for (const fs::path& p : files) out.push_back({p.stem().string(), "", 0, fs::absolute(p).string()});
  return out;
}

}  // namespace

std::vector<SceneSource> parse_scene_set(const std::string& spec) {
  std::error_code ec;
  if (fs::is_directory(spec, ec)) return folder(spec);
  if (spec.find(':') == std::string::npos) {
    throw Error("--scenes " + spec + ": neither a folder of scene files nor FAMILY:FROM-TO (e.g. eval:1000-1019)");
  }
  return family_range(spec);
}

void write_scene_file(const SceneSource& scene, const std::string& path) {
  std::string text;
  if (scene.path.empty()) {
    text = robot::sim::generate_scene(scene.family, scene.seed).text;  // checked by the physics
  } else {
    std::ifstream in(scene.path, std::ios::binary);
    std::ostringstream all;
    if (!(all << in.rdbuf())) throw Error("cannot read scene file " + scene.path);
    text = all.str();
    try {
      robot::sim::check_scene(robot::sim::load_scene(scene.path));
    } catch (const Error& e) {
      throw Error("scene " + scene.name + ": " + e.what());
    }
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!(out << text) || !out.flush()) throw Error(path + ": cannot write the scene file");
}

}  // namespace affmap::server
