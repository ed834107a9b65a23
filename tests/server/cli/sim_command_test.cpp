// `affmap sim snapshot|act|generate|check|sweep` end to end.

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/perception/cloud_io.h"
#include "tests/support/run_affmap.h"

namespace affmap {
namespace {

using Result = testing::CommandResult;

Result run(const testing::TempDir& dir, const std::string& args) { return testing::run_affmap(dir, args); }

TEST(SimCli, SnapshotWritesTheFrameWithGroundTruthLabels) {
  testing::TempDir dir;
  const Result r = run(dir, "sim snapshot --out " + dir.file("s.pcd") + " --png " + dir.file("s.png") +
                                " --truth push");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("217088 points"), std::string::npos) << r.out;
  const core::Cloud cloud = engine::perception::load_cloud(dir.file("s.pcd"));
  EXPECT_EQ(cloud.width, 512u);
  EXPECT_EQ(cloud.height, 424u);
  ASSERT_TRUE(cloud.has_labels());
  std::size_t pushable = 0;
  for (std::uint32_t l : cloud.labels) pushable += l;
  EXPECT_GT(pushable, 1000u);                 // the toys
  EXPECT_LT(pushable, cloud.size() / 2);     // not the table, floor, panel
  EXPECT_TRUE(std::filesystem::exists(dir.file("s.png")));
}

TEST(SimCli, ActPrintsWhatMoved) {
  testing::TempDir dir;
  // wooden_cube_2 stands at (0.57, 0.02) on the table (top at 0.72 m).
  const Result push = run(dir, "sim act --frame world --at 0.5475,0.02,0.745 --normal -1,0,0");
  ASSERT_EQ(push.code, 0) << push.err;
  EXPECT_NE(push.out.find("moved wooden_cube_2"), std::string::npos) << push.out;
  const Result table = run(dir, "sim act --frame world --at 0.75,-0.05,0.72 --normal 0,0,1");
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_EQ(table.out.find("moved"), std::string::npos) << table.out;
  const Result bad = run(dir, "sim act --at 1,2");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("--at must be X,Y,Z (three numbers), got \"1,2\""), std::string::npos) << bad.err;
}

TEST(SimCli, GenerateWritesOneScenePerSeedAndCheckValidatesIt) {
  testing::TempDir dir;
  const Result a = run(dir, "sim generate --family eval --seed 1003 --out " + dir.file("a.json"));
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.out.find("scene eval-1003, "), std::string::npos) << a.out;
  EXPECT_NE(a.out.find(" movable objects"), std::string::npos) << a.out;
  const Result b = run(dir, "sim generate --family eval --seed 1003 --out " + dir.file("b.json"));
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(testing::read_text(dir.file("a.json")), testing::read_text(dir.file("b.json")));
  const Result check = run(dir, "sim check --scene " + dir.file("a.json"));
  ASSERT_EQ(check.code, 0) << check.err;
  EXPECT_NE(check.out.find(": valid: "), std::string::npos) << check.out;
  EXPECT_NE(check.out.find("moved most"), std::string::npos) << check.out;
  const Result range = run(dir, "sim generate --family eval --seed 5 --out " + dir.file("c.json"));
  EXPECT_EQ(range.code, 1);
  EXPECT_NE(range.err.find("scene family eval takes seeds 1000 to 999999999, got 5"), std::string::npos) << range.err;
  // An object put 5 cm above the table does not rest there.
  nlohmann::json scene = nlohmann::json::parse(testing::read_text(dir.file("a.json")));
  for (nlohmann::json& object : scene["objects"]) {
    if (object.value("on", "") != "table") continue;
    object["position"][2] = object["position"][2].get<double>() + 0.05;
    break;
  }
  const std::string text = scene.dump();
  std::ofstream(dir.file("floating.json")) << text;
  const Result floating = run(dir, "sim check --scene " + dir.file("floating.json"));
  EXPECT_EQ(floating.code, 1);
  EXPECT_NE(floating.err.find("not a valid scene"), std::string::npos) << floating.err;
}

TEST(SimCli, SweepSetsTheDetectorBesideTheTruthPerObject) {
  testing::TempDir dir;
  const std::string lift = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/lift.json";
  const Result r = run(dir, "sim sweep --config " + lift + " --objects wooden_cube_2,toy_car --per-object 2 --csv " +
                                dir.file("rows.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("lift on "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wooden_cube_2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("toy_car"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nall "), std::string::npos) << r.out;
  // Two supervoxels of each object, one row each, every one of them a lift
  // of the object it lies on.
  const std::string rows = testing::read_text(dir.file("rows.csv"));
  std::size_t lines = 0, cube = 0;
  for (std::size_t at = rows.find('\n'); at != std::string::npos; at = rows.find('\n', at + 1)) ++lines;
  for (std::size_t at = rows.find(",wooden_cube_2,"); at != std::string::npos; at = rows.find(",wooden_cube_2,", at + 1)) {
    ++cube;
  }
  EXPECT_EQ(lines, 5u) << rows;
  EXPECT_EQ(cube, 2u) << rows;
  EXPECT_EQ(rows.rfind("segment,object,truth,truth_at_target,detected,", 0), 0u) << rows;
  // A cube's top lifted: the truth says it holds, and the gripper says so.
  EXPECT_NE(r.out.find("wooden_cube_2              2        2       2      2        2      2     100 %"),
            std::string::npos)
      << r.out;

  const Result unknown = run(dir, "sim sweep --config " + lift + " --objects teapot");
  EXPECT_EQ(unknown.code, 1);
  EXPECT_NE(unknown.err.find("--objects: no supervoxel of the first frame lies on \"teapot\" (seen: "),
            std::string::npos)
      << unknown.err;
}

TEST(SimCli, SweepStartsFromAStoredRunsLastState) {
  testing::TempDir dir;
  const std::string push = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/push.json";
  const Result stored = run(dir, "run --config " + push + " --iterations 2 --db " + dir.file("s.db") + " --out " +
                                     dir.file("run"));
  ASSERT_EQ(stored.code, 0) << stored.err;
  const Result r = run(dir, "sim sweep --db " + dir.file("s.db") + " --run 1 --objects wooden_cube_2 --per-object 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("push on "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" of the stored state's first frame's "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wooden_cube_2"), std::string::npos) << r.out;

  const Result neither = run(dir, "sim sweep --objects wooden_cube_2");
  EXPECT_EQ(neither.code, 1);
  EXPECT_NE(neither.err.find("sim sweep takes --config PRESET or --db STORE --run ID"), std::string::npos)
      << neither.err;
  const Result both = run(dir, "sim sweep --config " + push + " --db " + dir.file("s.db") + " --run 1");
  EXPECT_EQ(both.code, 1);
  const Result alone = run(dir, "sim sweep --config " + push + " --db " + dir.file("s.db"));
  EXPECT_EQ(alone.code, 1);
  EXPECT_NE(alone.err.find("--db and --run go together"), std::string::npos) << alone.err;
  const Result scene = run(dir, "sim --scene kitchen sweep --db " + dir.file("s.db") + " --run 1");
  EXPECT_EQ(scene.code, 1);
  EXPECT_NE(scene.err.find("--scene: a stored run is swept on its own scene"), std::string::npos) << scene.err;
  const Result missing = run(dir, "sim sweep --db " + dir.file("s.db") + " --run 7");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("7"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace affmap
