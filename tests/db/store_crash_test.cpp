// Crash safety at the store level: the driver (store_crash_driver.cpp) is
// killed with SIGKILL at random moments (AFFMAP_CRASHTEST_KILLS times,
// default 12; scripts/crashtest does 100). After each kill the file passes
// integrity_check, holds every acknowledged iteration and only whole ones,
// and its state rebuilds exactly the model of an uninterrupted run of that
// length; finally a last start resumes to the requested count and ends with
// the uninterrupted run's model and run-side state.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "db/store.h"
#include "store_fixture.h"
#include "synthetic_run.h"

extern char** environ;

namespace affmap::db {
namespace {

using testing::RawDb;
using testing::SyntheticRun;
using testing::TempDir;

constexpr std::uint64_t kSeed = 77;

/// One driver process with its stdout read line by line.
class Driver {
 public:
  Driver(const std::string& db, std::int64_t iterations, const std::string& dump) {
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    std::vector<std::string> args = {AFFMAP_CRASH_DRIVER, "--db", db, "--iterations",
                                     std::to_string(iterations), "--seed", std::to_string(kSeed),
                                     "--snapshot-every", "5"};
    if (!dump.empty()) {
      args.push_back("--dump");
      args.push_back(dump);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
      throw std::runtime_error("cannot start the driver");
    }
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    fd_ = fds[0];
  }
  ~Driver() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    close(fd_);
  }

  /// The next line, "" at end of output; fails the test after 120 s.
  std::string line() {
    for (;;) {
      const auto end = buffer_.find('\n');
      if (end != std::string::npos) {
        std::string out = buffer_.substr(0, end);
        buffer_.erase(0, end + 1);
        return out;
      }
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 120000) <= 0) throw std::runtime_error("driver silent for 120 s");
      char chunk[4096];
      const ssize_t n = read(fd_, chunk, sizeof(chunk));
      if (n <= 0) return "";
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

  /// SIGKILL, then the lines it had written. Returns the exit status.
  int kill_and_drain(std::vector<std::string>* rest) {
    kill(pid_, SIGKILL);
    return wait_and_drain(rest);
  }
  int wait_and_drain(std::vector<std::string>* rest) {
    for (std::string l; !(l = line()).empty();) rest->push_back(l);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return status;
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string buffer_;
};

int kills_requested() {
  const char* text = std::getenv("AFFMAP_CRASHTEST_KILLS");
  return text ? std::max(1, std::atoi(text)) : 12;
}

/// The state after a kill, checked through a plain connection and a reader.
void check_file(const std::string& path, std::int64_t acknowledged, std::int64_t* committed) {
  {
    RawDb raw(path);
    ASSERT_EQ(raw.text("PRAGMA integrity_check"), "ok");
    ASSERT_EQ(raw.text("SELECT count(*) FROM pragma_foreign_key_check"), "0");
    if (raw.integer("SELECT count(*) FROM runs") == 0) {
      ASSERT_EQ(acknowledged, 0);
      *committed = 0;
      return;
    }
    const long long n = raw.integer("SELECT count(*) FROM iterations");
    *committed = n;
    // Every acknowledged iteration; at most the one being acknowledged more.
    ASSERT_GE(n, acknowledged);
    ASSERT_LE(n, acknowledged + 1);
    if (n > 0) {
      ASSERT_EQ(raw.integer("SELECT max(iteration) FROM iterations"), n);
    }
    // Whole iterations only: 3 metrics each, a sample unless i % 7 == 6,
    // a snapshot every 5.
    ASSERT_EQ(raw.integer("SELECT count(*) FROM metrics"), 3 * n);
    ASSERT_EQ(raw.integer("SELECT count(*) FROM samples"), n - (n + 1) / 7);
    ASSERT_EQ(raw.integer("SELECT count(*) FROM samples WHERE iteration % 7 = 6"), 0);
    ASSERT_EQ(raw.integer("SELECT count(*) FROM snapshots"), (n + 4) / 5);
  }
  auto reader = Store::open_reader(path);
  const ResumeState state = reader->load_resume(reader->list_runs().at(0).id);
  ASSERT_EQ(state.next_iteration, *committed + 1);
  SyntheticRun reference(kSeed);
  for (std::int64_t i = 0; i < *committed; ++i) reference.step();
  if (*committed > 0) {
    ASSERT_EQ(state.model->to_json(), reference.model().to_json());
    ASSERT_EQ(state.state.at("explorer_rng").get<std::string>(),
              testing::rng_state(reference.explorer()));
  }
}

TEST(StoreCrash, SigkillAtRandomMomentsLosesNothingAcknowledgedAndResumesExactly) {
  TempDir dir;
  const std::string path = dir.file("crash.db");
  const int kills = kills_requested();
  const std::int64_t iterations = 30 + 3 * kills;
  std::mt19937 rng(20261214);
  std::int64_t acknowledged = 0;  // highest acknowledged iteration (0: none)
  int killed = 0, unacknowledged_commits = 0;
  while (killed < kills) {
    Driver driver(path, iterations, "");
    const int wait_acks = static_cast<int>(rng() % 6);
    const int delay_us = static_cast<int>(rng() % 3000);
    int acks = 0;
    bool finished = false;
    while (acks < wait_acks) {
      const std::string l = driver.line();
      if (l.empty() || l == "done") {
        finished = true;
        break;
      }
      if (l.rfind("ack ", 0) == 0) {
        acknowledged = std::stoll(l.substr(4));
        ++acks;
      }
    }
    if (finished) break;
    usleep(static_cast<useconds_t>(delay_us));
    std::vector<std::string> rest;
    driver.kill_and_drain(&rest);
    for (const auto& l : rest) {
      if (l.rfind("ack ", 0) == 0) acknowledged = std::stoll(l.substr(4));
    }
    ++killed;
    std::int64_t committed = 0;
    check_file(path, acknowledged, &committed);
    if (::testing::Test::HasFatalFailure()) {
      FAIL() << "after kill " << killed << " (acknowledged " << acknowledged << ")";
    }
    // Killed between the commit and the "ack" line: durable, not yet told.
    if (committed == acknowledged + 1) ++unacknowledged_commits;
    acknowledged = committed;  // the next driver resumes after what is in the file
  }
  EXPECT_GE(killed, std::min(kills, 10));
  std::printf("killed %d times; %d kills fell between a commit and its ack\n", killed,
              unacknowledged_commits);

  const std::string dump = dir.file("final.json");
  Driver last(path, iterations, dump);
  std::vector<std::string> lines;
  const int status = last.wait_and_drain(&lines);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  ASSERT_EQ(lines.back(), "done");
  SyntheticRun reference(kSeed);
  for (std::int64_t i = 0; i < iterations; ++i) reference.step();
  const nlohmann::json final = nlohmann::json::parse(affmap::testing::read_text(dump));
  EXPECT_EQ(final["next_iteration"], iterations + 1);
  EXPECT_EQ(final["model"], reference.model().to_json());
  EXPECT_EQ(final["explorer"], testing::rng_state(reference.explorer()));
  auto store = Store::open_reader(path);
  const RunInfo run = store->list_runs().at(0);
  EXPECT_EQ(run.status, RunStatus::finished);
  EXPECT_EQ(run.iteration_count, iterations);
  EXPECT_EQ(store->integrity_check(), "ok");
}

}  // namespace
}  // namespace affmap::db
