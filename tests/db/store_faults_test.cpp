// Faults of the file and the disk: each is a clear StoreError, nothing is
// half-written, and the store continues once the cause is gone.

#include "db/store.h"

#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "store_fixture.h"
#include "synthetic_run.h"

namespace affmap::db {
namespace {

using affmap::testing::read_text;
using testing::RawDb;
using testing::SyntheticRun;
using testing::TempDir;

StoreError open_error(const std::string& path, StoreOptions options = {}) {
  try {
    Store::open(path, options);
  } catch (const StoreError& e) {
    return e;
  }
  return StoreError(StoreErrorKind::other, "no error");
}

TEST(StoreFaults, AFileThatIsNotSqliteIsRefusedUntouched) {
  TempDir dir;
  std::string text;
  for (int i = 0; i < 300; ++i) text += "iteration,label,f0,f1\n";
  const std::string path = dir.write("notes.csv", text);
  const StoreError e = open_error(path);
  EXPECT_EQ(e.kind(), StoreErrorKind::not_a_database);
  EXPECT_EQ(std::string(e.what()),
            path + ": reading the file header failed (file is not a database): the file is not an "
                   "SQLite database: give the path of an affmap store or of a new file");
  EXPECT_EQ(read_text(path), text);
  EXPECT_FALSE(std::filesystem::exists(path + "-wal"));
}

TEST(StoreFaults, AnotherProgramsSqliteFileIsRefusedUntouched) {
  TempDir dir;
  const std::string path = dir.file("other.db");
  { RawDb(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE).exec("CREATE TABLE t (x); INSERT INTO t VALUES (1);"); }
  const std::string before = read_text(path);
  const StoreError e = open_error(path);
  EXPECT_EQ(e.kind(), StoreErrorKind::not_a_database);
  EXPECT_EQ(std::string(e.what()),
            path + ": an SQLite database that is not an affmap store (1 schema objects, no affmap "
                   "stamp): give the path of an affmap store or of a new file");
  EXPECT_EQ(read_text(path), before);
  EXPECT_EQ(RawDb(path).text("PRAGMA journal_mode"), "delete");  // not switched to WAL
}

TEST(StoreFaults, ASchemaFromTheFutureIsRefusedUntouched) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  { Store::open(path)->create_run(testing::new_run(), "test"); }
  { RawDb(path).exec("PRAGMA user_version = 2"); }
  const std::string before = read_text(path);
  const StoreError e = open_error(path);
  EXPECT_EQ(e.kind(), StoreErrorKind::future_schema);
  EXPECT_EQ(std::string(e.what()),
            path + ": store schema version 2 is newer than this affmap supports (1): upgrade "
                   "affmap; the file was not modified");
  try {
    Store::open_reader(path);
    FAIL();
  } catch (const StoreError& r) {
    EXPECT_EQ(r.kind(), StoreErrorKind::future_schema);
  }
  EXPECT_EQ(read_text(path), before);
}

/// Runs `body` in a child process as user nobody; returns what it wrote.
std::string as_nobody(const std::function<std::string()>& body) {
  int fds[2];
  if (pipe(fds) != 0) return "pipe failed";
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    std::string out;
    if (setgid(65534) != 0 || setuid(65534) != 0) {
      out = "setuid failed";
    } else {
      try {
        out = body();
      } catch (const StoreError& e) {
        out = std::string(to_string(e.kind())) + ": " + e.what();
      } catch (const std::exception& e) {
        out = std::string("other: ") + e.what();
      }
    }
    if (write(fds[1], out.data(), out.size()) < 0) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  std::string out;
  char buffer[512];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof(buffer))) > 0;) out.append(buffer, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return out;
}

TEST(StoreFaults, AMissingFolderIsAClearError) {
  TempDir dir;
  const std::string path = dir.file("no/such/folder/a.db");
  const StoreError e = open_error(path);
  EXPECT_EQ(e.kind(), StoreErrorKind::cannot_open);
  EXPECT_EQ(std::string(e.what()), path + ": opening failed (unable to open database file): check "
                                          "that the folder exists and that this user may read and "
                                          "write it");
}

TEST(StoreFaults, ADamagedFileIsReportedNotCrashedOn) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  {
    auto store = Store::open(path, testing::test_options());
    const RunId id = store->create_run(testing::new_run(), "test");
    store->begin_run(id, "test");
    SyntheticRun run(12);
    for (int i = 0; i < 30; ++i) store->append_iteration(id, run.step(), run.model());
  }
  ASSERT_FALSE(std::filesystem::exists(path + "-wal"));  // checkpointed at close
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096 * 6);
    const std::string garbage(4096 * 3, '\xab');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  try {
    auto store = Store::open_reader(path);
    EXPECT_NE(store->integrity_check(), "ok");
    try {
      store->load_resume(1);
    } catch (const StoreError& e) {
      EXPECT_TRUE(e.kind() == StoreErrorKind::corrupt || e.kind() == StoreErrorKind::not_found)
          << e.what();
    }
  } catch (const StoreError& e) {
    EXPECT_TRUE(e.kind() == StoreErrorKind::corrupt || e.kind() == StoreErrorKind::not_a_database)
        << e.what();
  }
}

TEST(StoreFaults, AReadOnlyFileOrFolderIsAClearErrorAndReadersStillRead) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to switch to an unprivileged user";
  TempDir dir;
  const std::string folder = dir.file("ro");
  std::filesystem::create_directory(folder);
  const std::string path = folder + "/a.db";
  { Store::open(path)->create_run(testing::new_run(), "test"); }
  chmod(dir.file("").c_str(), 0755);
  chmod(folder.c_str(), 0755);
  chmod(path.c_str(), 0444);
  const std::string before = read_text(path);
  EXPECT_EQ(as_nobody([&] { Store::open(path); return std::string("opened"); }),
            "read_only: " + path +
                ": the file is read-only for this user: check its permissions, or open it for "
                "reading only");
  chmod(folder.c_str(), 0555);  // an archive: no -wal or -shm can be created
  const std::string read = as_nobody([&] {
    return std::string("read ") + Store::open_reader(path)->list_runs().at(0).name;
  });
  EXPECT_EQ(read, "read push-boxes");  // an archive: read without -shm
  chmod(path.c_str(), 0666);  // a writable file in a read-only folder: no -wal possible
  const std::string write = as_nobody([&] {
    auto store = Store::open(path);
    store->create_run(testing::new_run(), "test");
    return std::string("wrote");
  });
  EXPECT_TRUE(write.rfind("read_only: ", 0) == 0 || write.rfind("cannot_open: ", 0) == 0) << write;
  EXPECT_NE(write.find(path), std::string::npos) << write;
  chmod(folder.c_str(), 0755);
  EXPECT_EQ(read_text(path), before);
  EXPECT_EQ(Store::open(path)->list_runs().size(), 1u);
}

TEST(StoreFaults, ALockedDatabaseTimesOutClearlyThenTheSameIterationGoesIn) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  StoreOptions options = testing::test_options();
  options.busy_timeout_ms = 100;
  auto store = Store::open(path, options);
  const RunId id = store->create_run(testing::new_run(), "test");
  store->begin_run(id, "test");
  SyntheticRun run(8);
  store->append_iteration(id, run.step(), run.model());
  const IterationRecord next = run.step();
  {
    RawDb other(path);
    ASSERT_EQ(other.exec("BEGIN IMMEDIATE; INSERT INTO events (run_id, at, origin, kind) "
                         "VALUES (1, 'now', 'shell', 'typing');"),
              "");
    try {
      store->append_iteration(id, next, run.model());
      FAIL();
    } catch (const StoreError& e) {
      EXPECT_EQ(e.kind(), StoreErrorKind::locked);
      EXPECT_EQ(std::string(e.what()),
                path + ": appending iteration 2 of run 1 failed (database is locked): another "
                       "connection held the database lock for more than 100 ms: is another "
                       "affmap (or a sqlite3 shell with an open transaction) writing it?");
    }
    other.exec("ROLLBACK");
  }
  store->append_iteration(id, next, run.model());
  EXPECT_EQ(store->run(id).iteration_count, 2);
  EXPECT_EQ(store->load_resume(id).model->to_json(), run.model().to_json());
}

/// Appends until the store reports a full disk; checks nothing partial.
void fill_until_full(Store& store, RunId id, SyntheticRun& run, IterationRecord* refused) {
  core::Cloud big;
  for (int i = 0; i < 4000; ++i) {
    core::Point p;
    p.x = static_cast<float>(i) * 1e-3f;
    p.y = static_cast<float>(i % 97);
    p.z = static_cast<float>(i % 13) * 0.37f;
    p.r = static_cast<std::uint8_t>(i * 7);
    big.points.push_back(p);
  }
  big.width = static_cast<std::uint32_t>(big.size());
  for (int i = 0; i < 10000; ++i) {
    IterationRecord r = run.step();
    r.scene = big;  // scenes make the file grow fast
    try {
      store.append_iteration(id, r, run.model());
    } catch (const StoreError& e) {
      EXPECT_EQ(e.kind(), StoreErrorKind::full) << e.what();
      EXPECT_NE(std::string(e.what()).find("is full: free space and retry"), std::string::npos)
          << e.what();
      *refused = r;
      return;
    }
  }
  FAIL() << "never full";
}

TEST(StoreFaults, AFullStoreKeepsEveryAcknowledgedIterationAndContinuesWhenThereIsRoom) {
  TempDir dir;
  const std::string path = dir.file("a.db");
  StoreOptions options = testing::test_options();
  options.scene_every = 1;
  options.scene_point_stride = 1;
  options.compress_above = 1000000000;  // scenes uncompressed: fills quickly
  options.max_page_count = 400;          // 1.6 MB
  std::int64_t acknowledged = 0;
  IterationRecord refused;
  SyntheticRun run(9);
  {
    auto store = Store::open(path, options);
    const RunId id = store->create_run(testing::new_run(), "test");
    store->begin_run(id, "test");
    fill_until_full(*store, id, run, &refused);
    acknowledged = refused.iteration - 1;
    EXPECT_GT(acknowledged, 0);
    EXPECT_EQ(store->run(id).iteration_count, acknowledged);
    EXPECT_EQ(store->integrity_check(), "ok");
  }
  RawDb raw(path);
  EXPECT_EQ(raw.integer("SELECT count(*) FROM iterations"), acknowledged);
  EXPECT_EQ(raw.integer("SELECT count(*) FROM scenes"), acknowledged);
  EXPECT_EQ(raw.integer("SELECT count(*) FROM metrics"), acknowledged * 3);
  EXPECT_EQ(raw.integer("SELECT count(*) FROM samples WHERE iteration > " +
                        std::to_string(acknowledged)),
            0);
  options.max_page_count = 0;  // room again
  auto store = Store::open(path, options);
  const RunId id = store->list_runs().at(0).id;
  // Still running and owned by this (live) process: the worker continues.
  store->append_iteration(id, refused, run.model());
  EXPECT_EQ(store->load_resume(id).model->to_json(), run.model().to_json());
}

TEST(StoreFaults, AFullDiskLikewise) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  TempDir dir;
  const std::string mount_point = dir.file("disk");
  std::filesystem::create_directory(mount_point);
  if (mount("tmpfs", mount_point.c_str(), "tmpfs", 0, "size=1200k") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << ")";
  }
  const std::string path = mount_point + "/a.db";
  std::int64_t acknowledged = 0;
  {
    StoreOptions options = testing::test_options();
    options.scene_every = 1;
    options.scene_point_stride = 1;
    options.compress_above = 1000000000;
    auto store = Store::open(path, options);
    const RunId id = store->create_run(testing::new_run(), "test");
    store->begin_run(id, "test");
    SyntheticRun run(10);
    IterationRecord refused;
    fill_until_full(*store, id, run, &refused);
    acknowledged = refused.iteration - 1;
    EXPECT_EQ(store->run(id).iteration_count, acknowledged);
  }
  {
    RawDb raw(path);
    EXPECT_EQ(raw.text("PRAGMA integrity_check"), "ok");
    EXPECT_EQ(raw.integer("SELECT count(*) FROM iterations"), acknowledged);
    EXPECT_EQ(raw.integer("SELECT count(*) FROM scenes"), acknowledged);
  }
  umount2(mount_point.c_str(), MNT_DETACH);
}

}  // namespace
}  // namespace affmap::db
