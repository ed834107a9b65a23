// Runs: creation, status, ownership, events, annotations, deletion.

#include "db/store.h"

#include <gtest/gtest.h>

#include "db/internal/process.h"
#include "store_fixture.h"
#include "synthetic_run.h"

namespace affmap::db {
namespace {

using testing::RawDb;
using testing::TempDir;

TEST(Store, CreatesAStampedWalFileWithTheDocumentedTables) {
  TempDir dir;
  const std::string path = dir.file("affmap.db");
  { auto store = Store::open(path); }
  RawDb raw(path);
  EXPECT_EQ(raw.integer("PRAGMA application_id"), 0x41464D50);
  EXPECT_EQ(raw.integer("PRAGMA user_version"), 1);
  EXPECT_EQ(raw.text("PRAGMA journal_mode"), "wal");
  for (const char* table : {"runs", "iterations", "samples", "snapshots", "metrics", "scenes",
                            "events", "labels"}) {
    EXPECT_EQ(raw.integer(std::string("SELECT count(*) FROM sqlite_master WHERE type = 'table' "
                                      "AND name = '") + table + "'"),
              1)
        << table;
  }
  // Reopening an existing store changes nothing.
  auto again = Store::open(path);
  EXPECT_TRUE(again->list_runs().empty());
  EXPECT_EQ(again->integrity_check(), "ok");
}

TEST(Store, CreateRunKeepsConfigTagsNotesAndVersionExactly) {
  TempDir dir;
  auto store = Store::open(dir.file("a.db"));
  NewRun r = testing::new_run();
  r.config["nested"] = {{"alpha", 0.1}, {"list", {1, 2.5, "x"}}, {"unicode", "Größe ✓"}};
  const RunId id = store->create_run(r, "cli");
  const RunInfo info = store->run(id);
  EXPECT_EQ(info.name, "push-boxes");
  EXPECT_EQ(info.config, r.config);
  EXPECT_EQ(info.tags, r.tags);
  EXPECT_EQ(info.notes, "first try");
  EXPECT_EQ(info.code_version, "0.1.0 (test)");
  EXPECT_EQ(info.status, RunStatus::created);
  EXPECT_EQ(info.iteration_count, 0);
  EXPECT_FALSE(info.owner.has_value());
  ASSERT_EQ(store->list_runs().size(), 1u);
  EXPECT_FALSE(store->find_run(id + 1).has_value());
  const auto events = store->events(id);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].event.kind, "created");
  EXPECT_EQ(events[0].event.origin, "cli");

  try {
    store->run(99);
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreErrorKind::not_found);
    EXPECT_EQ(std::string(e.what()), "no run 99 in " + dir.file("a.db"));
  }
  NewRun bad = r;
  bad.config = nlohmann::json::array();
  EXPECT_THROW(store->create_run(bad, "cli"), StoreError);
  bad = r;
  bad.name = "";
  EXPECT_THROW(store->create_run(bad, "cli"), StoreError);
}

TEST(Store, StatusFollowsTheRunLifeAndRecordsEachChange) {
  TempDir dir;
  auto store = Store::open(dir.file("a.db"));
  const RunId id = store->create_run(testing::new_run(), "cli");
  EXPECT_THROW(store->set_status(id, RunStatus::paused, "cli"), StoreError);  // not running
  const ResumeState begun = store->begin_run(id, "cli");
  EXPECT_EQ(begun.next_iteration, 1);
  EXPECT_FALSE(begun.model.has_value());
  RunInfo info = store->run(id);
  EXPECT_EQ(info.status, RunStatus::running);
  EXPECT_EQ(info.owner, internal::this_process_token());
  ASSERT_TRUE(info.started_at.has_value());
  EXPECT_THROW(store->begin_run(id, "cli"), StoreError);  // already running here

  store->set_status(id, RunStatus::paused, "operator:ana", "lunch");
  store->set_status(id, RunStatus::running, "operator:ana");
  store->heartbeat(id);
  store->set_status(id, RunStatus::finished, "run", "400 iterations");
  info = store->run(id);
  EXPECT_EQ(info.status, RunStatus::finished);
  EXPECT_EQ(info.status_reason, "400 iterations");
  EXPECT_TRUE(info.finished_at.has_value());
  EXPECT_FALSE(info.owner.has_value());
  try {
    store->begin_run(id, "cli");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(std::string(e.what()), "run 1 is finished and cannot be started again");
  }
  EXPECT_THROW(store->heartbeat(id), StoreError);  // no longer owned

  std::vector<std::string> kinds;
  for (const auto& e : store->events(id)) kinds.push_back(e.event.kind);
  EXPECT_EQ(kinds, (std::vector<std::string>{"created", "started", "status", "status", "status"}));
  const auto last = store->events(id).back();
  EXPECT_EQ(last.event.detail, (nlohmann::json{{"from", "running"}, {"to", "finished"},
                                               {"reason", "400 iterations"}}));
  EXPECT_EQ(store->events(id, last.id).size(), 0u);
}

TEST(Store, EventsAndAnnotations) {
  TempDir dir;
  auto store = Store::open(dir.file("a.db"));
  const RunId id = store->create_run(testing::new_run(), "cli");
  store->add_event(id, {"operator:bo", "command", {{"op", "pause"}}, 3});
  EXPECT_THROW(store->add_event(id, {"", "command", {}, std::nullopt}), StoreError);
  EXPECT_THROW(store->add_event(id, {"x", "command", nlohmann::json::array(), std::nullopt}),
               StoreError);
  EXPECT_THROW(store->add_event(42, {"x", "command", {}, std::nullopt}), StoreError);
  store->annotate(id, std::vector<std::string>{"good", "table-2"}, std::nullopt, "operator:bo");
  store->annotate(id, std::nullopt, std::string("camera bumped at 14:02"), "operator:bo");
  const RunInfo info = store->run(id);
  EXPECT_EQ(info.tags, (std::vector<std::string>{"good", "table-2"}));
  EXPECT_EQ(info.notes, "camera bumped at 14:02");
  const auto events = store->events(id);
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[1].event.iteration, 3);
  EXPECT_EQ(events[1].event.detail["op"], "pause");
}

TEST(Store, DeleteRemovesEverythingOfTheRunOnly) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  auto store = Store::open(path, testing::test_options());
  RunId ids[2];
  for (RunId& id : ids) {
    id = store->create_run(testing::new_run(), "cli");
    store->begin_run(id, "cli");
    testing::SyntheticRun run(1);
    for (int i = 0; i < 6; ++i) store->append_iteration(id, run.step(), run.model());
  }
  const RunId first = ids[0];
  EXPECT_THROW(store->delete_run(first), StoreError);  // running here
  store->set_status(first, RunStatus::stopped, "cli");
  const StoredSample sample = store->samples(first).front();
  store->relabel_sample(first, sample.id, core::opposite(sample.record.sample.label), "operator:ana");
  ASSERT_EQ(store->label_history(first).size(), 1u);
  store->delete_run(first);
  EXPECT_FALSE(store->find_run(first).has_value());
  RawDb raw(path);
  for (const char* table : {"iterations", "samples", "snapshots", "metrics", "events", "labels"}) {
    EXPECT_EQ(raw.integer(std::string("SELECT count(*) FROM ") + table + " WHERE run_id = " +
                          std::to_string(first)),
              0)
        << table;
    if (table != std::string("labels")) {
      EXPECT_GT(raw.integer(std::string("SELECT count(*) FROM ") + table + " WHERE run_id = " +
                            std::to_string(ids[1])),
                0)
          << table;
    }
  }
  EXPECT_EQ(store->integrity_check(), "ok");
  EXPECT_EQ(store->run(ids[1]).iteration_count, 6);
}

TEST(Store, ReaderSeesTheRunsAndRefusesToWrite) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  auto writer = Store::open(path);
  const RunId id = writer->create_run(testing::new_run(), "cli");
  auto reader = Store::open_reader(path);
  EXPECT_TRUE(reader->read_only());
  EXPECT_EQ(reader->run(id).name, "push-boxes");
  try {
    reader->create_run(testing::new_run(), "cli");
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreErrorKind::invalid);
    EXPECT_EQ(std::string(e.what()), path + ": cannot create a run: the store was opened read-only");
  }
  try {
    Store::open_reader(dir.file("missing.db"));
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreErrorKind::cannot_open);
    EXPECT_EQ(std::string(e.what()), dir.file("missing.db") +
                                         ": no store there (no such file; a run with --db FILE, or "
                                         "affmap serve --db FILE, creates one)");
  }
  try {
    Store::open_reader(dir.file("nowhere/missing.db"));
    FAIL();
  } catch (const StoreError& e) {
    EXPECT_EQ(e.kind(), StoreErrorKind::cannot_open);
    EXPECT_EQ(std::string(e.what()), dir.file("nowhere/missing.db") + ": no store there: the folder " +
                                         dir.file("nowhere") + " does not exist");
  }
}

}  // namespace
}  // namespace affmap::db
