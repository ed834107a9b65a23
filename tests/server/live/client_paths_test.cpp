// The files a client's run config may name: only under the data roots, after
// links and ".." are resolved, and refused with the same answer whether or
// not they exist.

#include "server/live/client_paths.h"

#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/live/command_error.h"
#include "tests/support/error_message.h"
#include "tests/support/temp_dir.h"

namespace affmap::server::live {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json scene_config(const std::string& scene) { return {{"robot", {{"sim", {{"scene", scene}}}}}}; }

/// The field and message of the refusal, or "" when the config is accepted.
std::pair<std::string, std::string> refusal(json config, const std::vector<fs::path>& roots) {
  try {
    confine_client_paths(config, roots);
  } catch (const CommandError& e) {
    EXPECT_EQ(e.kind(), CommandError::Kind::invalid_field);
    return {e.detail().value("field", ""), e.detail().value("message", "")};
  }
  return {"", ""};
}

class ClientPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(root_dir());
    fs::create_directories(outside_dir());
    dir_.write("data/scene.json", "{}");
    dir_.write("outside/secret.json", "{}");
    roots_ = resolved_data_roots({root_dir()});
  }
  fs::path root_dir() const { return dir_.file("data"); }
  fs::path outside_dir() const { return dir_.file("outside"); }

  testing::TempDir dir_;
  std::vector<fs::path> roots_;
};

TEST_F(ClientPaths, AFileUnderARootIsAcceptedAndNamedByItsResolvedPath) {
  json config = scene_config((root_dir() / "sub" / ".." / "scene.json").string());
  confine_client_paths(config, roots_);
  EXPECT_EQ(config["robot"]["sim"]["scene"], (roots_[0] / "scene.json").string());
}

TEST_F(ClientPaths, AFileOutsideTheRootsIsRefusedNamingTheFieldAndTheRoots) {
  const auto [field, message] = refusal(scene_config((outside_dir() / "secret.json").string()), roots_);
  EXPECT_EQ(field, "config.robot.sim.scene");
  EXPECT_NE(message.find("is outside the folders"), std::string::npos) << message;
  EXPECT_NE(message.find(roots_[0].string()), std::string::npos) << message;
  EXPECT_NE(message.find("--data DIR"), std::string::npos) << message;
}

TEST_F(ClientPaths, DotDotOutOfARootIsRefused) {
  const std::string escape = (root_dir() / ".." / "outside" / "secret.json").string();
  EXPECT_EQ(refusal(scene_config(escape), roots_).first, "config.robot.sim.scene");
  EXPECT_EQ(refusal(scene_config("/etc/passwd"), roots_).first, "config.robot.sim.scene");
}

TEST_F(ClientPaths, ALinkInsideARootToAFileOutsideIsRefused) {
  fs::create_symlink(outside_dir() / "secret.json", root_dir() / "link.json");
  fs::create_directory_symlink(outside_dir(), root_dir() / "linked");
  EXPECT_EQ(refusal(scene_config((root_dir() / "link.json").string()), roots_).first, "config.robot.sim.scene");
  EXPECT_EQ(refusal(scene_config((root_dir() / "linked" / "secret.json").string()), roots_).first,
            "config.robot.sim.scene");
}

TEST_F(ClientPaths, TheAnswerIsTheSameWhetherOrNotTheFileExists) {
  const std::string there = (outside_dir() / "secret.json").string();
  const std::string not_there = (outside_dir() / "nothing.json").string();
  std::string a = refusal(scene_config(there), roots_).second;
  std::string b = refusal(scene_config(not_there), roots_).second;
  a.replace(a.find(there), there.size(), "X");
  b.replace(b.find(not_there), not_there.size(), "X");
  EXPECT_EQ(a, b);
}

TEST_F(ClientPaths, AReplayFolderIsConfinedToo) {
  json config = {{"robot", {{"replay", {{"dir", "/"}}}}}};
  EXPECT_EQ(refusal(config, roots_).first, "config.robot.replay.dir");
  config["robot"]["replay"]["dir"] = root_dir().string();
  confine_client_paths(config, roots_);
  EXPECT_EQ(config["robot"]["replay"]["dir"], roots_[0].string());
}

TEST_F(ClientPaths, ASceneNameComesFromTheScenesFolderAndIsLeftAsItIs) {
  json config = scene_config("kitchen");
  confine_client_paths(config, roots_);
  EXPECT_EQ(config["robot"]["sim"]["scene"], "kitchen");
  // A config without paths, or with values of the wrong type, is the config
  // parser's to judge.
  json other = {{"iterations", 5}, {"robot", {{"sim", {{"scene", 3}}}}}};
  const json before = other;
  confine_client_paths(other, roots_);
  EXPECT_EQ(other, before);
  json null_config;
  confine_client_paths(null_config, roots_);
  EXPECT_TRUE(null_config.is_null());
}

TEST_F(ClientPaths, ARelativePathIsTakenFromTheWorkingFolder) {
  const fs::path before = fs::current_path();
  fs::current_path(root_dir());
  json inside = scene_config("scene.json");  // a name ending in .json is a path
  json outside = scene_config("../outside/secret.json");
  confine_client_paths(inside, roots_);
  const std::string refused = refusal(outside, roots_).first;
  fs::current_path(before);
  EXPECT_EQ(inside["robot"]["sim"]["scene"], (roots_[0] / "scene.json").string());
  EXPECT_EQ(refused, "config.robot.sim.scene");
}

TEST(DataRoots, ARootThatIsNotAFolderIsNamed) {
  testing::TempDir dir;
  const std::string file = dir.write("file.txt", "x");
  EXPECT_NE(testing::message_of([&] { resolved_data_roots({file}); }).find("data root " + file + " is not a folder"),
            std::string::npos);
  EXPECT_NE(testing::message_of([&] { resolved_data_roots({dir.file("missing")}); }).find("is not a folder"),
            std::string::npos);
}

TEST(DataRoots, ARootInsideAnotherIsDroppedAndTheDefaultsHoldTheStoresFolder) {
  testing::TempDir dir;
  fs::create_directories(dir.file("a/b"));
  const auto roots = resolved_data_roots({dir.file("a/b"), dir.file("a")});
  ASSERT_EQ(roots.size(), 1u);
  EXPECT_EQ(roots[0], fs::canonical(dir.file("a")));
  const auto defaults = resolved_data_roots(default_data_roots(dir.file("a/store.db")));
  EXPECT_NE(std::find(defaults.begin(), defaults.end(), fs::canonical(dir.file("a"))), defaults.end());
  EXPECT_NE(std::find(defaults.begin(), defaults.end(), fs::canonical(fs::path(AFFMAP_SOURCE_DIR) / "configs")),
            defaults.end());
}

}  // namespace
}  // namespace affmap::server::live
