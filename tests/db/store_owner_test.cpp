// A run left `running` by a process that is gone: killed and reaped, or
// killed and not yet reaped (a zombie, as a server's child is until its
// parent waits for it). Readers show it interrupted; the next writer marks
// it (at open, or on a sweep of a store opened before) and lets it be
// resumed.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "db/internal/process.h"
#include "db/store.h"
#include "store_fixture.h"

namespace affmap::db {
namespace {

using testing::TempDir;

// A child process creates a run and begins it, says so on a pipe, then waits
// to be killed. Returns its pid, the run's id and the owner token.
struct Owner {
  pid_t pid = 0;
  RunId run = 0;
  std::string token;
};

Owner start_owner(const std::string& path) {
  int fds[2];
  EXPECT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    auto store = Store::open(path, testing::test_options());
    const RunId id = store->create_run(testing::new_run(), "test");
    store->begin_run(id, "test");
    const std::string line = std::to_string(id) + " " + internal::this_process_token() + "\n";
    if (write(fds[1], line.data(), line.size()) < 0) _exit(2);
    close(fds[1]);
    for (;;) pause();
  }
  close(fds[1]);
  std::string text;
  char buffer[256];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) > 0;) text.append(buffer, static_cast<std::size_t>(n));
  close(fds[0]);
  Owner owner;
  owner.pid = pid;
  const auto space = text.find(' ');
  owner.run = std::stoll(text.substr(0, space));
  owner.token = text.substr(space + 1, text.size() - space - 2);
  return owner;
}

TEST(StoreOwner, AKilledOwnerIsGoneEvenBeforeItIsReaped) {
  TempDir dir;
  const std::string path = dir.file("runs.db");
  Store::open(path, testing::test_options());  // create the file
  const Owner owner = start_owner(path);
  ASSERT_TRUE(internal::process_alive(owner.token));
  // A writer opened while the owner lives (a server already up) marks
  // nothing at open, and nothing on a sweep yet.
  auto early = Store::open(path, testing::test_options());
  EXPECT_TRUE(early->interrupted_at_open().empty());
  EXPECT_TRUE(early->sweep_interrupted().empty());
  {
    auto reader = Store::open_reader(path);
    EXPECT_EQ(reader->run(owner.run).status, RunStatus::running);  // its owner lives
    EXPECT_THROW(reader->sweep_interrupted(), StoreError);
  }
  ASSERT_EQ(kill(owner.pid, SIGKILL), 0);
  // Not reaped yet: wait until the kernel has made it a zombie.
  for (int i = 0; i < 200 && internal::process_alive(owner.token); ++i) usleep(10000);
  siginfo_t info{};
  ASSERT_EQ(waitid(P_PID, static_cast<id_t>(owner.pid), &info, WEXITED | WNOWAIT), 0);  // still a zombie
  EXPECT_FALSE(internal::process_alive(owner.token));

  {
    auto reader = Store::open_reader(path);
    const RunInfo shown = reader->run(owner.run);
    EXPECT_EQ(shown.status, RunStatus::interrupted);
    EXPECT_NE(shown.status_reason.find("stopped without closing it"), std::string::npos) << shown.status_reason;
    ASSERT_EQ(reader->list_runs().size(), 1u);
    EXPECT_EQ(reader->list_runs()[0].status, RunStatus::interrupted);
  }
  // The writer that was already open finds it gone on its next sweep, and
  // may take the run again.
  EXPECT_EQ(early->sweep_interrupted(), std::vector<RunId>{owner.run});
  EXPECT_EQ(early->run(owner.run).status, RunStatus::interrupted);
  EXPECT_TRUE(early->sweep_interrupted().empty());
  EXPECT_NO_THROW(early->begin_run(owner.run, "test"));
  waitpid(owner.pid, nullptr, 0);
}

}  // namespace
}  // namespace affmap::db
