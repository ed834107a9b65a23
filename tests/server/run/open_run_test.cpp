// Opening runs, new and stored: the one place every entry point (affmap run,
// runs resume, the server's worker) builds, restores and wires a run.

#include "server/run/open_run.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "tests/support/temp_dir.h"

namespace affmap::server {
namespace {

const std::string kConfigs = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments";

engine::explore::ExperimentConfig push(std::int64_t iterations) {
  engine::explore::ExperimentConfig c = engine::explore::load_experiment(kConfigs + "/push.json");
  c.iterations = iterations;
  return c;
}

NewRunRecord record() {
  NewRunRecord r;
  r.name = "push";
  r.tags = {"open-run-test"};
  r.code_version = "test";
  return r;
}

// Hears each iteration and asks the store, at that moment, how many it holds.
class StoreWitness final : public RunListener {
 public:
  StoreWitness(db::Store& store, db::RunId id) : store_(store), id_(id) {}
  void on_iteration(const IterationReport& report, const engine::explore::Explorer&) override {
    heard.push_back(report.interaction.iteration);
    stored.push_back(store_.run(id_).iteration_count);
    targets.push_back(report.interaction.action.target.x());
  }
  std::vector<std::int64_t> heard, stored;
  std::vector<double> targets;

 private:
  db::Store& store_;
  db::RunId id_;
};

void step(OpenedRun& opened, std::int64_t until) {
  while (opened.run().explorer().iteration() < until) ASSERT_TRUE(opened.run().step());
}

TEST(OpenRun, ANewRunIsRecordedAndEveryIterationIsDurableBeforeAnyListenerHearsOfIt) {
  testing::TempDir dir;
  auto store = db::Store::open(dir.file("runs.db"));
  OpenedRun opened = open_new_run(push(3), RobotChoice{}, {}, store.get(), record(), "test");
  ASSERT_TRUE(opened.id());
  EXPECT_EQ(opened.next_iteration(), 1);
  const db::RunInfo info = store->run(*opened.id());
  EXPECT_EQ(info.status, db::RunStatus::running);
  EXPECT_EQ(info.tags, std::vector<std::string>{"open-run-test"});
  EXPECT_EQ(opened.stored_config(), info.config);
  StoreWitness witness(*store, *opened.id());
  opened.listen(store.get(), {&witness});
  step(opened, 3);
  EXPECT_EQ(witness.heard, (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(witness.stored, witness.heard);  // the store had it first
  EXPECT_THROW(opened.listen(store.get(), {}), Error);
}

TEST(OpenRun, AStoredRunGoesOnAsIfNeverInterrupted) {
  testing::TempDir dir;
  // Uninterrupted: 6 iterations in one go.
  auto whole_store = db::Store::open(dir.file("whole.db"));
  OpenedRun whole = open_new_run(push(6), RobotChoice{}, {}, whole_store.get(), record(), "test");
  StoreWitness whole_witness(*whole_store, *whole.id());
  whole.listen(whole_store.get(), {&whole_witness});
  step(whole, 6);

  // Stopped after 3, then opened again from the store.
  auto store = db::Store::open(dir.file("split.db"));
  db::RunId id = 0;
  {
    OpenedRun first = open_new_run(push(6), RobotChoice{}, {}, store.get(), record(), "test");
    id = *first.id();
    first.listen(store.get(), {});
    step(first, 3);
    store->set_status(id, db::RunStatus::stopped, "test", "stopped after 3");
  }
  StoredRunOpening how;
  how.begin_as = "test";
  OpenedRun again = open_stored_run(*store, id, how);
  EXPECT_EQ(again.id(), id);
  EXPECT_EQ(again.next_iteration(), 4);
  EXPECT_EQ(again.run().explorer().iteration(), 3);
  EXPECT_EQ(again.config().iterations, 6);
  StoreWitness witness(*store, id);
  again.listen(store.get(), {&witness});
  step(again, 6);
  EXPECT_EQ(witness.heard, (std::vector<std::int64_t>{4, 5, 6}));
  ASSERT_EQ(whole_witness.targets.size(), 6u);
  EXPECT_EQ(witness.targets, std::vector<double>(whole_witness.targets.begin() + 3, whole_witness.targets.end()));
  EXPECT_EQ(again.run().explorer().model().to_json(), whole.run().explorer().model().to_json());
}

TEST(OpenRun, ARunThatCannotBeBuiltLeavesNothingInTheStore) {
  testing::TempDir dir;
  auto store = db::Store::open(dir.file("runs.db"));
  engine::explore::ExperimentConfig config = push(3);
  config.robot = {{"sim", {{"scene", dir.file("missing-scene.json")}}}};
  EXPECT_THROW(open_new_run(config, RobotChoice{}, {}, store.get(), record(), "test"), Error);
  EXPECT_TRUE(store->list_runs().empty());
}

TEST(OpenRun, AStoredRunThatIsNotThereIsNamed) {
  testing::TempDir dir;
  auto store = db::Store::open(dir.file("runs.db"));
  try {
    open_stored_run(*store, 42, StoredRunOpening{});
    FAIL() << "opened a run that is not there";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("42"), std::string::npos) << e.what();
  }
}

TEST(OpenRun, ARunKeptInFilesOnlyHasNoStoreToWriteTo) {
  OpenedRun opened = open_new_run(push(1), RobotChoice{}, {}, nullptr, record(), "test");
  EXPECT_FALSE(opened.id());
  EXPECT_TRUE(opened.stored_config().is_null());
  testing::TempDir dir;
  auto store = db::Store::open(dir.file("runs.db"));
  EXPECT_THROW(opened.listen(store.get(), {}), Error);
}

}  // namespace
}  // namespace affmap::server
