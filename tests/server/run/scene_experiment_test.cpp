// The protocol over many scenes (`affmap experiment --scenes`): which
// scenes a spec names, the figures of a run and of a family, and a small
// experiment on two generated scenes, whose pooled results do not depend on
// how many runs went at once.

#include "server/run/scene_experiment.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "server/run/pooled_results.h"
#include "server/run/replication_figures.h"
#include "server/run/scene_set.h"
#include "tests/support/temp_dir.h"

namespace affmap::server {
namespace {

namespace fs = std::filesystem;

const std::string kConfigs = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments";

std::string message_of(const std::string& spec) {
  try {
    parse_scene_set(spec);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream all;
  all << in.rdbuf();
  return all.str();
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(SceneSet, FamilyRangeNamesEveryScene) {
  const std::vector<SceneSource> scenes = parse_scene_set("eval:1000-1002");
  ASSERT_EQ(scenes.size(), 3u);
  EXPECT_EQ(scenes[0].name, "eval-1000");
  EXPECT_EQ(scenes[2].name, "eval-1002");
  EXPECT_EQ(scenes[1].family, "eval");
  EXPECT_EQ(scenes[1].seed, 1001u);
  EXPECT_TRUE(scenes[1].path.empty());
  const std::vector<SceneSource> one = parse_scene_set("tuning:7");
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].name, "tuning-7");
}

TEST(SceneSet, BadSpecsAreNamed) {
  EXPECT_NE(message_of("eval:5-6").find("family eval takes seeds 1000"), std::string::npos) << message_of("eval:5-6");
  EXPECT_NE(message_of("eval:1002-1000").find("ends before it starts"), std::string::npos);
  EXPECT_NE(message_of("eval:x-3").find("\"x\" is not a seed"), std::string::npos);
  EXPECT_NE(message_of("kitchens:1-2").find("kitchens"), std::string::npos) << message_of("kitchens:1-2");
  EXPECT_NE(message_of("no-such-folder").find("neither a folder"), std::string::npos);
  testing::TempDir dir;
  fs::create_directories(dir.file("empty"));
  EXPECT_NE(message_of(dir.file("empty")).find("holds no scene file"), std::string::npos);
}

TEST(SceneSet, FolderGivesItsSceneFilesInNameOrder) {
  testing::TempDir dir;
  const std::string kitchen = read(std::string(AFFMAP_SOURCE_DIR) + "/configs/scenes/kitchen.json");
  fs::create_directories(dir.file("scenes"));
  dir.write("scenes/b.json", kitchen);
  dir.write("scenes/a.json", kitchen);
  dir.write("scenes/notes.txt", "not a scene");
  const std::vector<SceneSource> scenes = parse_scene_set(dir.file("scenes"));
  ASSERT_EQ(scenes.size(), 2u);
  EXPECT_EQ(scenes[0].name, "a");
  EXPECT_EQ(scenes[1].name, "b");
  write_scene_file(scenes[0], dir.file("copy.json"));
  EXPECT_EQ(read(dir.file("copy.json")), kitchen);
}

TEST(SceneSet, AnInvalidSceneFileIsRefusedNamingIt) {
  testing::TempDir dir;
  fs::create_directories(dir.file("scenes"));
  dir.write("scenes/broken.json", R"({"objects": 3})");
  const std::vector<SceneSource> scenes = parse_scene_set(dir.file("scenes"));
  try {
    write_scene_file(scenes[0], dir.file("copy.json"));
    FAIL() << "a broken scene was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken"), std::string::npos) << e.what();
  }
}

AccuracyCurve ramp(std::size_t n, double from, double to) {
  AccuracyCurve c;
  for (std::size_t i = 0; i < n; ++i) c.push_back(from + (to - from) * static_cast<double>(i) / static_cast<double>(n - 1));
  return c;
}

TEST(ReplicationFigures, AtFixedIterationsLowestAfterHalfAndMeans) {
  AccuracyCurve c = ramp(300, 0.5, 0.8);
  c[0] = std::nullopt;  // undefined at the first iteration
  c[200] = 0.6;         // a dip after 150
  const RunFigures f = run_figures(c);
  EXPECT_NEAR(*f.at_150, 0.5 + 0.3 * 149 / 299.0, 1e-12);
  EXPECT_NEAR(*f.at_300, 0.8, 1e-12);
  EXPECT_NEAR(*f.lowest_after_150, 0.6, 1e-12);  // the dip, below iteration 151's 0.65
  double sum = 0;
  for (std::size_t i = 1; i < 150; ++i) sum += *c[i];
  EXPECT_NEAR(*f.mean_1_150, sum / 149, 1e-12);
  const RunFigures shorter = run_figures(ramp(40, 0.5, 0.9));
  EXPECT_FALSE(shorter.at_50);
  EXPECT_FALSE(shorter.lowest_after_150);
  EXPECT_NEAR(*shorter.at_300, 0.9, 1e-12);  // the last iteration of a shorter run
}

TEST(ReplicationFigures, ObjectSpreadCountsUntriedObjectsAndTheTopShare) {
  const std::vector<std::string> movable = {"box", "can", "mug"};
  // "table" is acted on but not movable; "" is an action not executed.
  const std::vector<std::string> targets = {"box", "box", "table", "", "can", "box", "mug"};
  const ObjectSpread s = object_spread(targets, movable, 6);  // the last one ("mug") is past the first 6
  EXPECT_DOUBLE_EQ(*s.untried, 1.0);                           // mug
  EXPECT_DOUBLE_EQ(*s.top_share, 3.0 / 5.0);                   // box: 3 of the 5 executed
  EXPECT_FALSE(object_spread({"", ""}, movable).top_share);
  EXPECT_FALSE(object_spread(targets, {}).untried);
}

PooledRun run(const std::string& scene, std::size_t replication, double from, double to, const std::string& status = "finished") {
  PooledRun r;
  r.scene = scene;
  r.affordance = "push";
  r.replication = replication;
  r.status = status;
  r.curve = ramp(300, from, to);
  r.iterations = 300;
  r.spread.untried = from > 0.55 ? 0.0 : 2.0;
  r.spread.top_share = to / 4;
  r.label_agreement = from + 0.3;
  return r;
}

TEST(PooledResults, MeanOverFinishedRunsAndTheWorstScene) {
  const std::vector<PooledRun> runs = {run("a", 1, 0.5, 0.9), run("a", 2, 0.5, 0.7), run("b", 1, 0.6, 0.8),
                                       run("b", 2, 0.6, 1.0), run("c", 1, 0.1, 0.1, "failed")};
  const std::vector<PooledSummary> s = pool(runs);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].affordance, "push");
  EXPECT_EQ(s[0].scenes, 2u);  // the failed run's scene is not pooled
  EXPECT_EQ(s[0].runs, 4u);
  EXPECT_NEAR(*s[0].mean.at_300, (0.9 + 0.7 + 0.8 + 1.0) / 4, 1e-12);
  EXPECT_EQ(s[0].worst_scene, "a");  // its curves average 0.5 → 0.8, b's 0.6 → 0.9
  EXPECT_EQ(s[0].worst_runs, 2u);
  EXPECT_NEAR(*s[0].worst.at_300, 0.8, 1e-12);
  EXPECT_NEAR(*s[0].spread.untried, 1.0, 1e-12);  // 2, 2, 0, 0
  EXPECT_NEAR(*s[0].max_top_share, 0.25, 1e-12);  // the failed run's is not counted
  EXPECT_NEAR(*s[0].label_agreement, 0.85, 1e-12);  // 0.8, 0.8, 0.9, 0.9
  const PooledCurves curves = pool_curves(runs, "push", "a");
  ASSERT_EQ(curves.mean.size(), 300u);
  EXPECT_NEAR(*curves.low.back(), 0.8, 1e-12);
  EXPECT_NEAR(*curves.high.back(), 0.9, 1e-12);
  EXPECT_NEAR(*curves.worst.back(), 0.8, 1e-12);
}

SceneExperimentOptions small(const std::string& out, int jobs) {
  SceneExperimentOptions o;
  o.affordances = {"push"};
  o.replications = 1;
  o.iterations = 4;
  o.configs = kConfigs;
  o.jobs = jobs;
  o.out = out;
  return o;
}

TEST(SceneExperiment, TwoGeneratedScenesPooledTheSameWhateverTheJobs) {
  testing::TempDir dir;
  const std::vector<SceneSource> scenes = parse_scene_set("tuning:1-2");
  run_scene_experiment(scenes, small(dir.file("two"), 2));
  run_scene_experiment(scenes, small(dir.file("one"), 1));
  for (const char* scene : {"tuning-1", "tuning-2"}) {
    const std::string d = dir.file(std::string("two/scenes/") + scene);
    EXPECT_TRUE(fs::exists(d + "/scene.json")) << d;
    EXPECT_TRUE(fs::exists(d + "/push/rep1/metrics.csv")) << d;
    EXPECT_TRUE(fs::exists(d + "/push/best.json")) << d;
    EXPECT_EQ(lines_of(d + "/summary.csv").size(), 2u) << d;
  }
  const std::vector<std::string> pooled = lines_of(dir.file("two/pooled.csv"));
  ASSERT_EQ(pooled.size(), 3u);
  EXPECT_NE(pooled[0].find(",objects_untried_150,top_object_share_150,label_truth_agreement"), std::string::npos)
      << pooled[0];
  EXPECT_EQ(std::count(pooled[1].begin(), pooled[1].end(), ','), std::count(pooled[0].begin(), pooled[0].end(), ','));
  EXPECT_NE(pooled[1].back(), ',') << "the simulator's truth labels 4 pushes: " << pooled[1];
  EXPECT_EQ(pooled[1].rfind("tuning-1,push,1,1,finished,4,", 0), 0u) << pooled[1];
  EXPECT_EQ(pooled[2].rfind("tuning-2,push,1,1,finished,4,", 0), 0u) << pooled[2];
  EXPECT_EQ(read(dir.file("two/pooled.csv")), read(dir.file("one/pooled.csv")));
  EXPECT_EQ(read(dir.file("two/pooled_summary.csv")), read(dir.file("one/pooled_summary.csv")));
  const std::vector<std::string> summary = lines_of(dir.file("two/pooled_summary.csv"));
  ASSERT_EQ(summary.size(), 3u);
  EXPECT_EQ(summary[1].rfind("push,mean,,2,2,", 0), 0u) << summary[1];
  EXPECT_EQ(summary[2].rfind("push,worst_scene,tuning-", 0), 0u) << summary[2];
  EXPECT_TRUE(fs::exists(dir.file("two/push/pooled_curves.csv")));
}

TEST(SceneExperiment, ACompositeListedBeforeWhatItRequiresIsRefusedBeforeAnyRun) {
  testing::TempDir dir;
  SceneExperimentOptions o = small(dir.file("out"), 1);
  o.affordances = {"lift", "push"};
  try {
    run_scene_experiment(parse_scene_set("tuning:1"), o);
    FAIL() << "lift before push was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("list push before lift"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.file("out/scenes/tuning-1/lift")));
}

}  // namespace
}  // namespace affmap::server
