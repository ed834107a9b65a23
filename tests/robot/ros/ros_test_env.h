#pragma once
// A ROS master of the test process's own, on a free port, and child
// processes (sim_pr2_node) sharing its environment. roscpp reads
// ROS_MASTER_URI once per process, so one master serves the whole process:
// it is a GoogleTest environment, started before the first test.

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

extern char** environ;

namespace affmap::testing {

inline int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
  socklen_t size = sizeof address;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &size);
  const int port = ntohs(address.sin_port);
  ::close(fd);
  return port;
}

/// A child process, killed (SIGTERM, then SIGKILL) when destroyed.
class Child {
 public:
  explicit Child(const std::vector<std::string>& argv, const std::string& log = "/dev/null") {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    if (posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() { stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool running() const { return pid_ > 0 && ::waitpid(pid_, nullptr, WNOHANG) == 0; }
  /// SIGKILL: the process dies without a word to anyone (a crashed server).
  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 50; ++i) {
      if (::waitpid(pid_, nullptr, WNOHANG) == pid_) {
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(40));
    }
    kill();
  }

 private:
  pid_t pid_ = -1;
};

/// rosmaster --core on a free port, with ROS_HOME and ROS_LOG_DIR in a
/// temporary folder; the environment is set for this process and its children.
class RosMasterEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    port_ = free_port();
    home_ = std::filesystem::temp_directory_path() / ("affmap-ros-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(home_ / "log");
    const std::string uri = "http://127.0.0.1:" + std::to_string(port_);
    ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
    ::setenv("ROS_IP", "127.0.0.1", 1);
    ::unsetenv("ROS_HOSTNAME");
    ::setenv("ROS_HOME", home_.c_str(), 1);
    ::setenv("ROS_LOG_DIR", (home_ / "log").c_str(), 1);
    start_master();
  }
  /// A new master on the same port (the old one must be stopped): it knows
  /// none of the nodes that registered with the old one.
  void start_master() {
    master_ = std::make_unique<Child>(
        std::vector<std::string>{"/usr/bin/rosmaster", "--core", "-p", std::to_string(port_)},
        (home_ / "master.log").string());
  }
  void kill_master() { master_.reset(); }
  void TearDown() override {
    master_.reset();
    std::error_code ec;
    std::filesystem::remove_all(home_, ec);
  }
  const std::filesystem::path& home() const { return home_; }

 private:
  int port_ = 0;
  std::filesystem::path home_;
  std::unique_ptr<Child> master_;
};

}  // namespace affmap::testing
