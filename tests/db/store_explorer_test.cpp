// The store with the real Explorer, wired as the run wires it (state
// without the model, which the store keeps; the model put back on
// resume): a run stopped after any iteration and resumed from the store
// makes the same choices and ends in the same state as one that never
// stopped, given the same observations — relabels included.

#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "db/store.h"
#include "engine/explore/explorer.h"
#include "store_fixture.h"
#include "tests/support/scripted_world.h"

namespace affmap::db {
namespace {

using engine::explore::Explorer;
using engine::explore::Interaction;
using engine::explore::Scene;
using testing::TempDir;

using affmap::testing::ScriptedDetector;

Scene describe(core::Observation o) { return affmap::testing::describe_scripted(std::move(o)); }
core::Observation observation(double stamp) { return affmap::testing::scripted_observation(stamp); }

std::unique_ptr<Explorer> make_explorer() {
  engine::explore::AffordanceSpec spec;
  spec.name = "push";
  spec.bootstrap.min_per_class = 3;
  engine::cmm::Options options;
  options.initial_variance = 1e-4;
  return std::make_unique<Explorer>(spec, engine::explore::ExplorationOptions{}, options, 2, describe,
                                    std::make_unique<ScriptedDetector>(),
                                    std::vector<engine::explore::Requirement>{}, 5);
}

/// The run: an explorer, the scripted robot's clock, the store (optional).
struct ScriptedRun {
  std::unique_ptr<Explorer> explorer = make_explorer();
  double stamp = 0;  // the robot-side state
  Store* store = nullptr;
  RunId id = 0;

  Interaction step() {
    explorer->observe(observation(stamp++));
    explorer->next_action();
    Interaction done = *explorer->outcome(core::Outcome{}, observation(stamp++));
    if (store) record(done);
    return done;
  }

  // What a store listener of the run does with each interaction.
  void record(const Interaction& done) {
    IterationRecord r;
    r.iteration = done.iteration;
    if (done.sample) r.sample = SampleRecord{*done.sample, done.action, done.outcome, {}};
    r.metrics = {{"choice_probability", done.choice_probability}};
    nlohmann::json state = explorer->state();
    state.erase("model");  // the store keeps the model (snapshots + samples)
    r.state = {{"explorer", state}, {"robot", {{"stamp", stamp}}}};
    store->append_iteration(id, r, explorer->model());
  }

  // What `affmap runs resume ID` does.
  void resume(const ResumeState& from) {
    if (!from.model) return;
    nlohmann::json state = from.state.at("explorer");
    state["model"] = from.model->to_json();
    explorer->restore(state);
    stamp = from.state.at("robot").at("stamp").get<double>();
  }
};

void expect_same(const Interaction& a, const Interaction& b) {
  EXPECT_EQ(a.iteration, b.iteration);
  EXPECT_EQ(a.action.segment_id, b.action.segment_id) << a.iteration;
  EXPECT_EQ(a.choice_probability, b.choice_probability) << a.iteration;
  ASSERT_EQ(a.sample.has_value(), b.sample.has_value());
  if (a.sample) {
    EXPECT_EQ(a.sample->label, b.sample->label);
  }
}

TEST(StoreExplorer, AStoppedRunResumesToTheSameChoicesAndState) {
  constexpr int kIterations = 30;
  ScriptedRun reference;
  std::vector<Interaction> expected;
  for (int i = 0; i < kIterations; ++i) expected.push_back(reference.step());

  for (int stop : {1, 4, 11, 17, 29}) {
    TempDir dir;
    const std::string path = dir.file("a.db");
    RunId id = 0;
    {
      auto store = Store::open(path, testing::test_options());
      id = store->create_run(testing::new_run(), "test");
      store->begin_run(id, "test");
      ScriptedRun first;
      first.store = store.get();
      first.id = id;
      for (int i = 0; i < stop; ++i) first.step();
    }  // the process stops here, whatever the way
    testing::RawDb(path).exec("UPDATE runs SET owner = 'elsewhere:1:1'");
    auto store = Store::open(path, testing::test_options());
    ScriptedRun second;
    second.store = store.get();
    second.id = id;
    second.resume(store->begin_run(id, "test"));
    for (int i = stop; i < kIterations; ++i) expect_same(second.step(), expected[static_cast<std::size_t>(i)]);
    EXPECT_EQ(second.explorer->state(), reference.explorer->state()) << "stopped at " << stop;
  }
}

TEST(StoreExplorer, ARelabelledRunResumesToTheRelabelledState) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  auto store = Store::open(path, testing::test_options());
  const RunId id = store->create_run(testing::new_run(), "test");
  store->begin_run(id, "test");
  ScriptedRun run;
  run.store = store.get();
  run.id = id;
  for (int i = 0; i < 12; ++i) run.step();
  // An operator's correction reaches the worker, which swaps the model.
  const StoredSample s = store->samples(id)[4];
  run.explorer->replace_model(
      store->relabel_sample(id, s.id, core::opposite(s.record.sample.label), "operator:ana"));
  for (int i = 0; i < 3; ++i) run.step();
  const nlohmann::json at_stop = run.explorer->state();
  ScriptedRun resumed;
  resumed.resume(store->load_resume(id));
  EXPECT_EQ(resumed.explorer->state(), at_stop);
  EXPECT_EQ(resumed.stamp, run.stamp);
  for (int i = 0; i < 5; ++i) expect_same(resumed.step(), run.step());
}

}  // namespace
}  // namespace affmap::db
