// Store::import_runs: runs of other stores merged in, everything of them,
// with new ids, their origin recorded, idempotent, the source untouched.

#include "db/store.h"

#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>

#include "db/store_error.h"
#include "store_fixture.h"
#include "synthetic_run.h"

namespace affmap::db {
namespace {

using testing::SyntheticRun;
using testing::TempDir;

/// A store at `path` with `runs` runs of `iterations` each (the first one
/// relabelled once, the last one left running by a process that is gone).
std::vector<RunId> make_store(const std::string& path, int runs, int iterations, std::uint64_t seed) {
  std::vector<RunId> ids;
  auto store = Store::open(path, testing::test_options());
  for (int r = 0; r < runs; ++r) {
    const RunId id = store->create_run(testing::new_run(), "test");
    store->begin_run(id, "test");
    SyntheticRun run(seed + static_cast<std::uint64_t>(r));
    for (int i = 0; i < iterations; ++i) store->append_iteration(id, run.step(), run.model());
    if (r == 0 && store->samples(id).size() > 2) {
      const StoredSample s = store->samples(id).at(2);
      store->relabel_sample(id, s.id, core::opposite(s.record.sample.label), "operator:ana", "looked again");
    }
    if (r + 1 < runs) store->set_status(id, RunStatus::finished, "test");
    ids.push_back(id);
  }
  return ids;
}

/// Everything of a run that must arrive unchanged, ids aside.
void expect_same_run(Store& a, RunId ia, Store& b, RunId ib) {
  const RunInfo ra = a.run(ia), rb = b.run(ib);
  EXPECT_EQ(ra.name, rb.name);
  EXPECT_EQ(ra.config, rb.config);
  EXPECT_EQ(ra.created_at, rb.created_at);
  EXPECT_EQ(ra.iteration_count, rb.iteration_count);
  EXPECT_EQ(ra.sample_count, rb.sample_count);
  const auto sa = a.samples(ia), sb = b.samples(ib);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t k = 0; k < sa.size(); ++k) {
    EXPECT_EQ(sa[k].iteration, sb[k].iteration);
    EXPECT_EQ(sa[k].record.sample.feature, sb[k].record.sample.feature);
    EXPECT_EQ(sa[k].record.sample.label, sb[k].record.sample.label);
    EXPECT_EQ(sa[k].record.details, sb[k].record.details);
  }
  const auto ma = a.metrics(ia), mb = b.metrics(ib);
  ASSERT_EQ(ma.size(), mb.size());
  for (std::size_t k = 0; k < ma.size(); ++k) {
    EXPECT_EQ(ma[k].metric.name, mb[k].metric.name);
    EXPECT_EQ(ma[k].metric.value, mb[k].metric.value);  // bit for bit, NULL as NULL
  }
  const auto la = a.label_history(ia), lb = b.label_history(ib);
  ASSERT_EQ(la.size(), lb.size());
  for (std::size_t k = 0; k < la.size(); ++k) {
    EXPECT_EQ(la[k].who, lb[k].who);
    EXPECT_EQ(la[k].new_label, lb[k].new_label);
  }
  // The classifier and the run-side state a resume would continue from.
  EXPECT_EQ(a.load_resume(ia).model->to_json(), b.load_resume(ib).model->to_json());
  EXPECT_EQ(a.iteration_state(ia, ra.iteration_count), b.iteration_state(ib, rb.iteration_count));
}

TEST(StoreImport, RunsArriveWholeWithNewIdsAndTheirOrigin) {
  TempDir dir;
  const std::vector<RunId> src = make_store(dir.file("task.db"), 2, 9, 5);
  auto lab = Store::open(dir.file("lab.db"), testing::test_options());
  const RunId own = lab->create_run(testing::new_run(), "test");  // ids 1.. are taken here

  const std::vector<ImportedRun> done = lab->import_runs(dir.file("task.db"), "cli");
  ASSERT_EQ(done.size(), 2u);
  auto task = Store::open_reader(dir.file("task.db"));
  for (std::size_t k = 0; k < done.size(); ++k) {
    ASSERT_TRUE(done[k].id);
    EXPECT_NE(*done[k].id, own);
    EXPECT_EQ(done[k].source_id, src[k]);
    EXPECT_EQ(done[k].iterations, 9);
    expect_same_run(*task, src[k], *lab, *done[k].id);
    const auto events = lab->events(*done[k].id);
    ASSERT_FALSE(events.empty());
    const Event& last = events.back().event;
    EXPECT_EQ(last.kind, "imported");
    EXPECT_EQ(last.detail.at("source_file"), std::filesystem::absolute(dir.file("task.db")).lexically_normal().string());
    EXPECT_EQ(last.detail.at("source_run_id"), src[k]);
    EXPECT_FALSE(last.detail.at("source_host").get<std::string>().empty());
  }
  // The run left running there arrives interrupted, resumable here.
  EXPECT_EQ(lab->run(*done[0].id).status, RunStatus::finished);
  EXPECT_EQ(lab->run(*done[1].id).status, RunStatus::interrupted);
  EXPECT_FALSE(lab->run(*done[1].id).owner);
  EXPECT_EQ(lab->begin_run(*done[1].id, "test").next_iteration, 10);
  EXPECT_EQ(lab->integrity_check(), "ok");
}

TEST(StoreImport, ImportingTheSameRunAgainSkipsItEvenFromACopiedFile) {
  TempDir dir;
  make_store(dir.file("task.db"), 1, 4, 7);
  std::filesystem::copy_file(dir.file("task.db"), dir.file("moved.db"));
  auto lab = Store::open(dir.file("lab.db"), testing::test_options());
  const auto first = lab->import_runs(dir.file("task.db"), "cli");
  ASSERT_TRUE(first.at(0).id);
  const auto again = lab->import_runs(dir.file("moved.db"), "cli");
  ASSERT_EQ(again.size(), 1u);
  EXPECT_FALSE(again[0].id);
  EXPECT_EQ(again[0].already, first[0].id);
  EXPECT_EQ(again[0].already_iterations, 4);
  EXPECT_EQ(lab->list_runs().size(), 1u);

  // The source went on since: still skipped, and the counts say so.
  {
    auto task = Store::open(dir.file("task.db"), testing::test_options());
    const RunId id = task->list_runs().at(0).id;
    const ResumeState resume = task->load_resume(id);  // still owned by this process
    SyntheticRun run(7, resume);
    task->append_iteration(id, run.step(), run.model());
  }
  const auto later = lab->import_runs(dir.file("task.db"), "cli");
  EXPECT_EQ(later.at(0).iterations, 5);
  EXPECT_EQ(later.at(0).already_iterations, 4);
}

TEST(StoreImport, RefusesWhatIsNotAStoreAndItselfLeavingEverythingAsItWas) {
  TempDir dir;
  auto lab = Store::open(dir.file("lab.db"), testing::test_options());
  lab->create_run(testing::new_run(), "test");
  const std::string text = dir.write("notes.txt", "not a database at all, but long enough to have a header.....");
  EXPECT_THROW(lab->import_runs(text, "cli"), StoreError);
  EXPECT_THROW(lab->import_runs(dir.file("missing.db"), "cli"), StoreError);
  try {
    lab->import_runs(dir.file("lab.db"), "cli");
    ADD_FAILURE() << "imported a store into itself";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("this store itself"), std::string::npos) << e.what();
  }
  EXPECT_EQ(lab->list_runs().size(), 1u);
  // The connection is usable after each refusal (the source was detached).
  make_store(dir.file("task.db"), 1, 2, 3);
  EXPECT_TRUE(lab->import_runs(dir.file("task.db"), "cli").at(0).id);
  EXPECT_TRUE(lab->import_runs(dir.file("task.db"), "cli").at(0).already);
}

}  // namespace
}  // namespace affmap::db
