// The run manager's registry entries (server/live/run_entry.h) and the maps
// of a stored run (server/live/stored_maps.h), on real runs in a real store.

#include "server/live/run_entry.h"

#include <string>

#include <gtest/gtest.h>

#include "db/run_status.h"
#include "db/store.h"
#include "server/live/stored_maps.h"
#include "server/run/open_run.h"
#include "tests/support/temp_dir.h"

namespace affmap::server::live {
namespace {

const std::string kConfigs = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments";

NewRunRecord record(const std::string& name) {
  NewRunRecord r;
  r.name = name;
  r.tags = {"run-entry-test"};
  r.code_version = "test";
  return r;
}

/// A push run of the preset, `iterations` of its 10 done and durable.
db::RunId push_run(db::Store& store, std::int64_t iterations) {
  engine::explore::ExperimentConfig config = engine::explore::load_experiment(kConfigs + "/push.json");
  config.iterations = 10;
  config.metrics_every = 100;  // the ground truth only where needed: these tests read no metric
  OpenedRun opened = open_new_run(config, RobotChoice{}, {}, &store, record("push"), "test");
  opened.listen(&store, {});
  while (opened.run().explorer().iteration() < iterations) EXPECT_TRUE(opened.run().step());
  return *opened.id();
}

TEST(RunEntry, AStoredRecordGivesWhatTheRunExploresAndDropsItsConfig) {
  testing::TempDir dir;
  auto store = db::Store::open(dir.file("runs.db"));
  const db::RunId id = push_run(*store, 0);
  const RunEntry e = RunEntry::of_record(store->run(id));
  EXPECT_EQ(e.info.id, id);
  EXPECT_TRUE(e.info.config.is_null());
  EXPECT_EQ(e.affordance, "push");
  EXPECT_EQ(e.primitive, "push");
  EXPECT_EQ(e.detector, "change");
  EXPECT_EQ(e.iterations, 10);
  EXPECT_EQ(e.robot, "sim");
  EXPECT_EQ(e.experiment.at("affordance").at("name"), "push");
  EXPECT_EQ(e.affordances, nlohmann::json::parse(R"([{"name": "push", "colour": "#e6194b"}])"));
}

TEST(RunEntry, ARecordWithoutAnExperimentLeavesItsFieldsEmpty) {
  db::RunInfo info;
  info.id = 7;
  info.config = {{"something", "else"}};
  const RunEntry e = RunEntry::of_record(info);
  EXPECT_EQ(e.info.id, 7);
  EXPECT_TRUE(e.info.config.is_null());
  EXPECT_EQ(e.affordance, "");
  EXPECT_EQ(e.iterations, 0);
  EXPECT_TRUE(e.affordances.empty());
}

TEST(RunEntry, TheAffordancesMapListsTheRequirementsFirstWithTheirColours) {
  const nlohmann::json stored = nlohmann::json::parse(R"({
    "experiment": {"affordance": {"name": "lift", "colour": "#3cb44b", "requires": ["push", 3]}},
    "required_colours": {"push": "#e6194b"}})");
  EXPECT_EQ(affordance_layers(stored), nlohmann::json::parse(
      R"([{"name": "push", "colour": "#e6194b"}, {"name": "lift", "colour": "#3cb44b"}])"));
  EXPECT_TRUE(affordance_layers(nlohmann::json("not an object")).empty());
}

TEST(RunEntry, ASummaryShowsTheStoredStatusUnlessTheLiveStateSaysMore) {
  RunEntry e;
  e.info.id = 3;
  e.info.name = "p";
  e.info.status = db::RunStatus::stopped;
  e.info.iteration_count = 12;
  e.affordance = "push";
  e.metrics = {{"samples_effect", 5.0}, {"samples_no_effect", 7.0}, {"balanced_accuracy", 0.75},
               {"precision", std::nullopt}};
  nlohmann::json s = run_summary(e, LiveStatus{});
  EXPECT_EQ(s["status"], "stopped");
  EXPECT_EQ(s["live"], false);
  EXPECT_EQ(s["resumable"], true);  // a stopped run may begin again
  EXPECT_EQ(s["iteration"], 12);
  EXPECT_EQ(s["samples"], nlohmann::json::parse(R"({"effect": 5, "no_effect": 7})"));
  EXPECT_EQ(s["components"], nlohmann::json::parse(R"({"effect": 0, "no_effect": 0})"));
  EXPECT_EQ(s["quality"]["balanced_accuracy"], 0.75);
  EXPECT_TRUE(s["quality"]["precision"].is_null());  // recorded without a value
  EXPECT_TRUE(s["quality"]["recall"].is_null());     // not recorded
  EXPECT_TRUE(s["pending"].is_null());

  e.info.status = db::RunStatus::running;
  LiveStatus live;
  live.live = true;
  live.status = "awaiting_label";
  live.pending = "pause";
  live.awaiting = {{"iteration", 13}};
  s = run_summary(e, live);
  EXPECT_EQ(s["status"], "awaiting_label");
  EXPECT_EQ(s["live"], true);
  EXPECT_EQ(s["resumable"], false);  // live runs are not resumed
  EXPECT_EQ(s["pending"], "pause");
  EXPECT_EQ(s["awaiting"]["iteration"], 13);

  e.info.status = db::RunStatus::created;
  EXPECT_EQ(run_summary(e, LiveStatus{})["resumable"], false);  // started, not resumed
}

/// push_run() in a store of its own at `db`, closed afterwards.
db::RunId stored_push_run(const std::string& db, std::int64_t iterations) {
  auto store = db::Store::open(db);
  return push_run(*store, iterations);
}

TEST(StoredMaps, AStoredRunsMapsAreOfItsLatestKeptScene) {
  testing::TempDir dir;
  const std::string db = dir.file("runs.db");
  const db::RunId id = stored_push_run(db, 7);
  auto store = db::Store::open_reader(db);
  std::int64_t latest = 0;
  for (std::int64_t i = 1; i <= 7; ++i) {
    if (store->scene(id, i)) latest = i;
  }
  ASSERT_GT(latest, 0) << "the run kept no scene";
  const auto maps = stored_run_maps(db, id, 7);
  ASSERT_TRUE(maps);
  EXPECT_EQ(maps->run(), id);
  EXPECT_EQ(maps->iteration(), latest);
  EXPECT_FALSE(maps->live());
  EXPECT_GT(maps->supervoxels(), 10u);
}

TEST(StoredMaps, ARunThatNeverIteratedHasNone) {
  testing::TempDir dir;
  const std::string db = dir.file("runs.db");
  const db::RunId id = stored_push_run(db, 0);
  EXPECT_EQ(stored_run_maps(db, id, 0), nullptr);
}

}  // namespace
}  // namespace affmap::server::live
