// Resume (exact, after any stop), interrupted runs, label corrections.

#include "db/store.h"

#include <gtest/gtest.h>

#include "store_fixture.h"
#include "synthetic_run.h"

namespace affmap::db {
namespace {

using testing::RawDb;
using testing::SyntheticRun;
using testing::TempDir;

/// The model and run-side generator of an uninterrupted run of n iterations.
SyntheticRun uninterrupted(std::uint64_t seed, int n) {
  SyntheticRun run(seed);
  for (int i = 0; i < n; ++i) run.step();
  return run;
}

TEST(StoreResume, EveryStopPointResumesToTheUninterruptedModel) {
  // Stop after each count of iterations (between and on snapshots), resume
  // through a fresh Store, continue to 20: the model and the run-side state
  // equal those of a run that never stopped.
  const SyntheticRun reference = uninterrupted(11, 20);
  for (int stop = 0; stop <= 20; stop += 3) {
    TempDir dir;
    const std::string path = dir.file("a.db");
    RunId id = 0;
    {
      auto store = Store::open(path, testing::test_options());
      id = store->create_run(testing::new_run(), "test");
      store->begin_run(id, "test");
      SyntheticRun run(11);
      for (int i = 0; i < stop; ++i) store->append_iteration(id, run.step(), run.model());
      // The process "dies": no status change, the Store just goes away.
    }
    RawDb(path).exec("UPDATE runs SET owner = 'other-host:1:1'");  // as if another process
    auto store = Store::open(path, testing::test_options());
    ASSERT_EQ(store->interrupted_at_open(), std::vector<RunId>{id});
    EXPECT_EQ(store->run(id).status, RunStatus::interrupted);
    const ResumeState resume = store->begin_run(id, "test");
    ASSERT_EQ(resume.next_iteration, stop + 1);
    EXPECT_EQ(resume.model.has_value(), stop > 0);
    if (stop > 0) {
      EXPECT_EQ(resume.snapshot_iteration, 1 + ((stop - 1) / 4) * 4) << stop;
      EXPECT_EQ(resume.model->to_json(), uninterrupted(11, stop).model().to_json()) << stop;
    }
    SyntheticRun run(11, resume);
    while (run.next_iteration() <= 20) store->append_iteration(id, run.step(), run.model());
    EXPECT_EQ(run.model().to_json(), reference.model().to_json()) << "stopped at " << stop;
    EXPECT_TRUE(run.explorer() == reference.explorer());
    EXPECT_EQ(store->load_resume(id).model->to_json(), reference.model().to_json());
    const auto kinds = store->events(id);
    EXPECT_EQ(std::count_if(kinds.begin(), kinds.end(),
                            [](const StoredEvent& e) { return e.event.kind == "resumed"; }),
              1);
  }
}

TEST(StoreResume, ALiveWriterIsNotMarkedInterruptedNorTakenOver) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  auto writer = Store::open(path);
  const RunId id = writer->create_run(testing::new_run(), "test");
  writer->begin_run(id, "test");
  // A second open in this (live) process: the run stays running.
  auto other = Store::open(path);
  EXPECT_TRUE(other->interrupted_at_open().empty());
  EXPECT_EQ(other->run(id).status, RunStatus::running);
  EXPECT_THROW(other->begin_run(id, "test"), StoreError);
  // A dead pid on this host is recognised.
  RawDb raw(path);
  const std::string token = writer->run(id).owner.value();
  const std::string host = token.substr(0, token.find(':'));
  raw.exec("UPDATE runs SET owner = '" + host + ":999999999:1'");
  auto third = Store::open(path);
  EXPECT_EQ(third->interrupted_at_open(), std::vector<RunId>{id});
  const auto events = third->events(id);
  EXPECT_EQ(events.back().event.detail["to"], "interrupted");
  EXPECT_EQ(events.back().event.origin, "store");
}

TEST(StoreResume, RelabelKeepsHistoryAndRebuildsFromTheCorrectedSamples) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  auto store = Store::open(path, testing::test_options());
  const RunId id = store->create_run(testing::new_run(), "test");
  store->begin_run(id, "test");
  SyntheticRun run(21);
  for (int i = 0; i < 10; ++i) store->append_iteration(id, run.step(), run.model());
  const StoredSample target = store->samples(id)[3];
  const core::Label old_label = target.record.sample.label;

  engine::cmm::Model rebuilt = store->relabel_sample(id, target.id, core::opposite(old_label),
                                                     "operator:ana", "the box slid back");
  std::vector<core::Sample> corrected;
  for (const auto& s : store->samples(id)) corrected.push_back(s.record.sample);
  EXPECT_EQ(corrected[3].label, core::opposite(old_label));
  EXPECT_EQ(corrected[3].source, core::LabelSource::operator_);
  const auto expected = engine::cmm::Model::rebuild(48, SyntheticRun::options(21), corrected);
  EXPECT_EQ(rebuilt.to_json(), expected.to_json());
  EXPECT_EQ(store->load_resume(id).model->to_json(), expected.to_json());

  const auto history = store->label_history(id);
  ASSERT_EQ(history.size(), 1u);
  EXPECT_EQ(history[0].sample_id, target.id);
  EXPECT_EQ(history[0].old_label, old_label);
  EXPECT_EQ(history[0].new_label, core::opposite(old_label));
  EXPECT_EQ(history[0].old_source, target.record.sample.source);
  EXPECT_EQ(history[0].who, "operator:ana");
  EXPECT_EQ(history[0].reason, "the box slid back");
  EXPECT_EQ(history[0].at_iteration, 10);

  // The old model is refused; the rebuilt one continues, and resumes exactly.
  IterationRecord next = run.step();
  EXPECT_THROW(store->append_iteration(id, next, run.model()), StoreError);
  rebuilt.add(next.sample->sample.feature, next.sample->sample.label);
  store->append_iteration(id, next, rebuilt);
  EXPECT_EQ(store->load_resume(id).model->to_json(), rebuilt.to_json());

  try {
    store->relabel_sample(id, target.id, core::opposite(old_label), "operator:ana");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(std::string(e.what()), "sample " + std::to_string(target.id) + " of run 1 already has label " +
                                         std::string(core::to_string(core::opposite(old_label))));
  }
  EXPECT_THROW(store->relabel_sample(id, 9999, core::Label::effect, "ana"), StoreError);
  EXPECT_THROW(store->relabel_sample(id, target.id, old_label, ""), StoreError);
  // Back to the first label: a second correction, the first stays.
  store->relabel_sample(id, target.id, old_label, "operator:bo");
  EXPECT_EQ(store->label_history(id).size(), 2u);
}

}  // namespace
}  // namespace affmap::db
