// The real headless run (`affmap run --db`, simulator and perception
// included) killed with SIGKILL at random moments, then resumed, until it
// reaches its iteration count. After every kill the store is intact, holds
// every acknowledged iteration (a row of samples.csv is written only after
// its commit) and no partial one. scripts/crashtest does many more kills.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "db/store.h"
#include "engine/core/error.h"
#include "tests/support/temp_dir.h"

extern char** environ;

namespace affmap::server {
namespace {

// Starts the command with stdout and stderr appended to `log`.
pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  EXPECT_EQ(rc, 0) << "cannot start " << args.front();
  return pid;
}

// Starts the command; kills it after `ms` unless it ended; returns true when
// it ended by itself (exit status in *status).
bool run_and_kill(const std::vector<std::string>& args, int ms, const std::string& log, int* status) {
  const pid_t pid = spawn(args, log);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid, status, WNOHANG) == pid) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  waitpid(pid, status, 0);
  return false;
}

std::int64_t csv_last_iteration(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last.empty() ? 0 : std::stoll(last.substr(0, last.find(',')));
}

// Starts the command and kills it once the store holds `iterations` of run 1.
void kill_after_iterations(const std::vector<std::string>& args, std::int64_t iterations,
                           const std::string& db, const std::string& log) {
  const pid_t pid = spawn(args, log);
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    ASSERT_NE(waitpid(pid, &status, WNOHANG), pid) << "ended before it was killed; log in " << log;
    try {
      auto store = db::Store::open_reader(db);
      if (store->run(1).iteration_count >= iterations) break;
    } catch (const Error&) {
      // not created yet
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The simulator's world, the generators and the classifier come back from
// the store: the resumed run's later iterations are those of a run that
// never stopped.
TEST(RunCrash, AResumedSimRunEqualsAnUninterruptedOne) {
  testing::TempDir dir;
  const std::string binary = AFFMAP_BINARY;
  const std::string config = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/push.json";
  int status = 0;
  ASSERT_TRUE(run_and_kill({binary, "run", "--config", config, "--iterations", "10", "--db",
                            dir.file("a.db"), "--out", dir.file("a")},
                           120000, dir.file("log"), &status));
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  kill_after_iterations({binary, "run", "--config", config, "--iterations", "10", "--db",
                         dir.file("b.db"), "--out", dir.file("b")},
                        4, dir.file("b.db"), dir.file("log"));
  ASSERT_TRUE(run_and_kill({binary, "runs", "--db", dir.file("b.db"), "resume", "1", "--out", dir.file("b")},
                           120000, dir.file("log"), &status));
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "log in " << dir.file("log");
  auto a = db::Store::open_reader(dir.file("a.db"));
  auto b = db::Store::open_reader(dir.file("b.db"));
  const auto sa = a->samples(1), sb = b->samples(1);
  ASSERT_EQ(sa.size(), sb.size());
  for (std::size_t i = 0; i < sa.size(); ++i) {
    EXPECT_EQ(sa[i].iteration, sb[i].iteration);
    EXPECT_EQ(sa[i].record.action.segment_id, sb[i].record.action.segment_id) << "iteration " << sa[i].iteration;
    EXPECT_EQ(sa[i].record.sample.label, sb[i].record.sample.label);
    EXPECT_EQ(sa[i].record.sample.feature, sb[i].record.sample.feature);
  }
  // Files: the killed run's rows, then the resumed ones, as the uninterrupted run's.
  std::vector<std::string> rows_b = lines_of(dir.file("b/samples.csv"));
  std::vector<std::string> rows_a = lines_of(dir.file("a/samples.csv"));
  ASSERT_EQ(rows_a.size(), 11u);
  EXPECT_EQ(rows_b.back(), rows_a.back());
}

TEST(RunCrash, KilledRunsResumeToTheEndWithEveryAcknowledgedIteration) {
  testing::TempDir dir;
  const std::string db = dir.file("runs.db"), out = dir.file("out"), log = dir.file("log");
  const std::string binary = AFFMAP_BINARY;
  const std::string config = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments/push.json";
  std::mt19937 rng(2024);
  // A run's first iteration simulates the ground truth of the whole first
  // frame (seconds): the first kill leaves it time to commit a few; later
  // iterations, and resumed runs (their truth comes back from the store),
  // take about a second.
  std::uniform_int_distribution<int> delay_ms(1500, 5000);
  const int kills = 10;

  // A long run, killed 10 times at random moments and resumed each time.
  int status = 0;
  std::vector<std::string> command = {binary, "run", "--config", config, "--iterations", "1000",
                                      "--db", db, "--out", out};
  std::int64_t acknowledged = 0;
  for (int k = 0; k < kills; ++k) {
    ASSERT_FALSE(run_and_kill(command, k == 0 ? 15000 : delay_ms(rng), log, &status)) << "ended by itself; log in " << log;
    auto store = db::Store::open_reader(db);
    ASSERT_EQ(store->integrity_check(), "ok");
    const db::RunInfo run = store->run(1);
    // Every acknowledged iteration (a samples.csv row, written after its
    // commit) is in the store, and nothing stored before is lost.
    EXPECT_LE(csv_last_iteration(out + "/samples.csv"), run.iteration_count);
    EXPECT_GE(run.iteration_count, acknowledged);
    acknowledged = run.iteration_count;
    // No partial iteration: every stored iteration has all its metrics (the
    // 17 of StoreListener's iteration_metrics).
    EXPECT_EQ(static_cast<std::int64_t>(store->metrics(1).size()), 17 * run.iteration_count);
    // Resumed by `affmap run --resume` with its folder, or by `affmap runs
    // resume` without one, which finds the folder the run was started with.
    if (k % 2 == 0) {
      command = {binary, "run", "--resume", "1", "--db", db, "--out", out};
    } else {
      command = {binary, "runs", "--db", db, "resume", "1"};
    }
  }
  // The last resume runs to the requested count.
  const std::int64_t target = acknowledged + 3;
  command.insert(command.end(), {"--iterations", std::to_string(target)});
  ASSERT_TRUE(run_and_kill(command, 120000, log, &status));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "exit " << status << "; log in " << log;
  auto store = db::Store::open_reader(db);
  EXPECT_EQ(store->integrity_check(), "ok");
  const db::RunInfo run = store->run(1);
  EXPECT_EQ(run.status, db::RunStatus::finished);
  EXPECT_EQ(run.iteration_count, target);
  EXPECT_EQ(csv_last_iteration(out + "/samples.csv"), target);
  EXPECT_GT(acknowledged, 0) << "no kill fell after an iteration";
}

}  // namespace
}  // namespace affmap::server
