// `affmap run` end to end: what its options change in the config, and what not.

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/run_affmap.h"

namespace affmap {
namespace {

using nlohmann::json;

// --strategy changes the strategy only: the config's coverage and other
// exploration options stay as written (they were once reset to defaults).
TEST(RunCli, StrategyChangesOnlyTheStrategy) {
  testing::TempDir dir;
  json config = json::parse(std::ifstream(std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/push.json"));
  config["exploration"] = {{"strategy", "cmm"},
                           {"max_unreachable_per_scene", 7},
                           {"coverage", {{"radius", 0.05}, {"visits", 3}, {"floor", 1}}}};
  std::ofstream(dir.file("push.json")) << config.dump();
  const testing::CommandResult r = testing::run_affmap(
      dir, "run --config " + dir.file("push.json") + " --strategy random --iterations 1 --out " + dir.file("out"));
  ASSERT_EQ(r.code, 0) << r.err;
  const json run = json::parse(std::ifstream(dir.file("out/run.json")));
  const json& e = run.at("config").at("exploration");
  EXPECT_EQ(e.at("strategy"), "random");
  EXPECT_EQ(e.at("max_unreachable_per_scene"), 7);
  EXPECT_DOUBLE_EQ(e.at("coverage").at("radius").get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(e.at("coverage").at("visits").get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(e.at("coverage").at("floor").get<double>(), 1.0);
}

}  // namespace
}  // namespace affmap
