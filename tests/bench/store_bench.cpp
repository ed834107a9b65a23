// The store's cost per iteration during a run, with synchronous = FULL on
// the real disk: the median wall time of Store::append_iteration (one
// transaction: iteration row + sample + 3 metrics + event, a classifier
// snapshot when due, commit with fsync) around 10, 100 and 400 samples,
//   - with the default snapshot policy (a snapshot every 10 iterations),
//   - with a snapshot at every iteration (the commits that carry one),
// and the size of the file after a 400-iteration run (scenes excluded).
// Model training is done before the timed call; only the store is timed.
// The floor set by the disk is measured too: a one-row transaction with
// synchronous = FULL (one fsync of the WAL). Each series is run --repeat
// times (default 3) and the medians are over all of them, as fsync
// latency varies with the machine's other I/O. The thread's CPU time per
// commit is given beside the wall time: on a machine shared with compilers
// it tells the store's own work from waiting for a core or for the disk.
//
//   affmap_store_bench [--dir DIR] [--repeat N] [--out FILE.json]

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include "db/store.h"
#include "tests/db/synthetic_run.h"

namespace {

using namespace affmap;
using Clock = std::chrono::steady_clock;

struct Args {
  std::string dir = std::filesystem::temp_directory_path().string();
  std::string out;
  int repeat = 3;
};

/// Times of one-row commits with synchronous = FULL in WAL mode (ms).
std::vector<double> fsync_floor(const std::string& path, int commits) {
  std::filesystem::remove(path);
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_exec(db, "PRAGMA journal_mode = WAL; PRAGMA synchronous = FULL; CREATE TABLE t (x BLOB)",
               nullptr, nullptr, nullptr);
  std::vector<double> times;
  for (int i = 0; i < commits; ++i) {
    const auto start = Clock::now();
    sqlite3_exec(db, "BEGIN IMMEDIATE; INSERT INTO t VALUES (randomblob(200)); COMMIT",
                 nullptr, nullptr, nullptr);
    times.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  sqlite3_close(db);
  std::filesystem::remove(path);
  return times;
}

std::uintmax_t file_size(const std::string& path) {
  std::error_code ec;
  std::uintmax_t total = 0;
  for (const char* suffix : {"", "-wal", "-shm"}) {
    const auto n = std::filesystem::file_size(path + suffix, ec);
    if (!ec) total += n;
  }
  return total;
}

double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

struct Times {
  std::vector<double> wall, cpu;
};

/// Runs `iterations` iterations; returns the append times (ms) of those
/// whose sample count is within ±10 of each target.
std::vector<Times> run(const std::string& path, const db::StoreOptions& options,
                                     int iterations, const std::vector<int>& targets,
                                     bool only_snapshots) {
  std::filesystem::remove(path);
  auto store = db::Store::open(path, options);
  db::NewRun info;
  info.name = "bench";
  info.code_version = "bench";
  const db::RunId id = store->create_run(info, "bench");
  store->begin_run(id, "bench");
  db::testing::SyntheticRun synthetic(2026);
  std::vector<Times> times(targets.size());
  for (int i = 0; i < iterations; ++i) {
    const db::IterationRecord record = synthetic.step();
    const auto start = Clock::now();
    const double cpu_start = thread_cpu_ms();
    const db::IterationAck ack = store->append_iteration(id, record, synthetic.model());
    const double cpu = thread_cpu_ms() - cpu_start;
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (only_snapshots && !ack.snapshot_written) continue;
    const auto n = static_cast<int>(synthetic.model().sample_count());
    for (std::size_t t = 0; t < targets.size(); ++t) {
      if (std::abs(n - targets[t]) > 10) continue;
      times[t].wall.push_back(ms);
      times[t].cpu.push_back(cpu);
    }
  }
  return times;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--dir") args.dir = argv[i + 1];
    else if (key == "--out") args.out = argv[i + 1];
    else if (key == "--repeat") args.repeat = std::max(1, std::atoi(argv[i + 1]));
  }
  const std::string path = args.dir + "/affmap-store-bench.db";
  const std::vector<int> targets = {10, 100, 400};
  // 470 iterations: 400 samples are reached (one iteration in 7 learns nothing).
  const int iterations = 470;

  db::StoreOptions policy;  // defaults: snapshot every 10
  db::StoreOptions every = policy;
  every.snapshot_every = 1;
  std::vector<Times> with_policy(targets.size()), with_snapshot(targets.size());
  std::vector<double> floor;
  for (int r = 0; r < args.repeat; ++r) {
    const auto a = run(path, policy, iterations, targets, false);
    const auto b = run(path, every, iterations, targets, true);
    auto append = [](Times& to, const Times& from) {
      to.wall.insert(to.wall.end(), from.wall.begin(), from.wall.end());
      to.cpu.insert(to.cpu.end(), from.cpu.begin(), from.cpu.end());
    };
    for (std::size_t t = 0; t < targets.size(); ++t) {
      append(with_policy[t], a[t]);
      append(with_snapshot[t], b[t]);
    }
    const auto f = fsync_floor(path, 40);
    floor.insert(floor.end(), f.begin(), f.end());
  }

  // Size of a 400-iteration run with the defaults, after the store is closed.
  run(path, policy, 400, {}, false);
  const std::uintmax_t size = file_size(path);
  std::filesystem::remove(path);

  nlohmann::json out = {{"synchronous", "FULL"}, {"dir", args.dir}, {"commits", nlohmann::json::array()}};
  std::printf("store commit, synchronous=FULL, on %s\n", args.dir.c_str());
  std::printf("median ms per commit: wall (thread CPU)\n");
  std::printf("%8s  %24s  %24s\n", "samples", "policy: snapshot every 10", "snapshot in the commit");
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const Times& a = with_policy[t];
    const Times& b = with_snapshot[t];
    std::printf("%8d  %13.3f (%7.3f)  %13.3f (%7.3f)\n", targets[t], median(a.wall), median(a.cpu),
                median(b.wall), median(b.cpu));
    out["commits"].push_back({{"samples", targets[t]},
                              {"policy_wall_ms", median(a.wall)},
                              {"policy_cpu_ms", median(a.cpu)},
                              {"policy_commits", a.wall.size()},
                              {"snapshot_wall_ms", median(b.wall)},
                              {"snapshot_cpu_ms", median(b.cpu)},
                              {"snapshot_commits", b.wall.size()}});
  }
  std::printf("floor: one-row commit (one fsync): median %.3f ms\n", median(floor));
  std::printf("file after 400 iterations (48-d, no scenes): %.2f MB\n", static_cast<double>(size) / 1e6);
  out["floor_one_row_commit_ms"] = median(floor);
  out["repeat"] = args.repeat;
  out["db_bytes_400_iterations"] = size;
  if (!args.out.empty()) std::ofstream(args.out) << out.dump(2) << "\n";
  return 0;
}
