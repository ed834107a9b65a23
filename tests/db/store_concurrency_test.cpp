// Readers never block the writer: WAL, one connection per thread.

#include "db/store.h"

#include <atomic>
#include <thread>

#include <gtest/gtest.h>

#include "store_fixture.h"
#include "synthetic_run.h"

namespace affmap::db {
namespace {

using testing::RawDb;
using testing::SyntheticRun;
using testing::TempDir;

TEST(StoreConcurrency, AReaderHoldingALongReadDoesNotStopIterations) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  StoreOptions no_wait = testing::test_options();
  no_wait.busy_timeout_ms = 0;  // any lock conflict would fail the append at once
  auto writer = Store::open(path, no_wait);
  const RunId id = writer->create_run(testing::new_run(), "test");
  writer->begin_run(id, "test");
  SyntheticRun run(2);
  writer->append_iteration(id, run.step(), run.model());

  RawDb reader(path, SQLITE_OPEN_READONLY);
  ASSERT_EQ(reader.exec("BEGIN"), "");
  ASSERT_EQ(reader.integer("SELECT count(*) FROM iterations"), 1);  // the read has begun
  for (int i = 0; i < 30; ++i) writer->append_iteration(id, run.step(), run.model());
  // The reader still sees its snapshot, the writer's work is committed.
  EXPECT_EQ(reader.integer("SELECT count(*) FROM iterations"), 1);
  EXPECT_EQ(writer->run(id).iteration_count, 31);
  ASSERT_EQ(reader.exec("COMMIT"), "");
  EXPECT_EQ(reader.integer("SELECT count(*) FROM iterations"), 31);
}

TEST(StoreConcurrency, ReaderThreadsAndAWriterThreadRunTogether) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  auto writer = Store::open(path, testing::test_options());
  const RunId id = writer->create_run(testing::new_run(), "test");
  writer->begin_run(id, "test");
  std::atomic<bool> done{false};
  std::atomic<int> failures{0}, reads{0};
  std::vector<std::thread> readers;
  for (int t = 0; t < 3; ++t) {
    readers.emplace_back([&] {
      auto reader = Store::open_reader(path, testing::test_options());
      std::int64_t last = 0;
      while (!done) {
        try {
          const ResumeState state = reader->load_resume(id);  // one consistent read
          const std::int64_t n = state.run.iteration_count;
          if (n < last || (n > 0 && !state.model) ||
              (state.model && state.model->sample_count() !=
                                  static_cast<std::size_t>(state.run.sample_count))) {
            ++failures;
          }
          last = n;
          reader->list_runs();
          ++reads;
        } catch (const std::exception&) {
          ++failures;
        }
      }
    });
  }
  SyntheticRun run(4);
  for (int i = 0; i < 60; ++i) writer->append_iteration(id, run.step(), run.model());
  done = true;
  for (auto& t : readers) t.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_GT(reads.load(), 0);
  EXPECT_EQ(writer->load_resume(id).model->to_json(), run.model().to_json());
}

TEST(StoreConcurrency, TwoWritersOfDifferentRunsTakeTurns) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  auto first = Store::open(path, testing::test_options());
  auto second = Store::open(path, testing::test_options());
  const RunId a = first->create_run(testing::new_run("a"), "test");
  const RunId b = second->create_run(testing::new_run("b"), "test");
  std::thread ta([&] {
    first->begin_run(a, "test");
    SyntheticRun run(1);
    for (int i = 0; i < 25; ++i) first->append_iteration(a, run.step(), run.model());
  });
  second->begin_run(b, "test");
  SyntheticRun run(2);
  for (int i = 0; i < 25; ++i) second->append_iteration(b, run.step(), run.model());
  ta.join();
  EXPECT_EQ(second->run(a).iteration_count, 25);
  EXPECT_EQ(first->run(b).iteration_count, 25);
  EXPECT_EQ(first->integrity_check(), "ok");
}

}  // namespace
}  // namespace affmap::db
