// The store's cost per iteration during a run, with synchronous = FULL on
// the real disk: the median wall time of Store::append_iteration (one
// transaction: iteration row + sample + 3 metrics + event, a classifier
// snapshot when due, commit with fsync) around 10, 100 and 400 samples,
//   - with the default snapshot policy (a snapshot every 10 iterations),
//   - with a snapshot at every iteration (the commits that carry one),
// and the size of the file after a 400-iteration run (scenes excluded).
// Model training is done before the timed call; only the store is timed.
//
//   affmap_store_bench [--dir DIR] [--out FILE.json]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/store.h"
#include "tests/db/synthetic_run.h"

namespace {

using namespace affmap;
using Clock = std::chrono::steady_clock;

struct Args {
  std::string dir = std::filesystem::temp_directory_path().string();
  std::string out;
};

std::uintmax_t file_size(const std::string& path) {
  std::error_code ec;
  std::uintmax_t total = 0;
  for (const char* suffix : {"", "-wal", "-shm"}) {
    const auto n = std::filesystem::file_size(path + suffix, ec);
    if (!ec) total += n;
  }
  return total;
}

/// Runs `iterations` iterations; returns the append times (ms) of those
/// whose sample count is within ±10 of each target.
std::vector<std::vector<double>> run(const std::string& path, const db::StoreOptions& options,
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
  std::vector<std::vector<double>> times(targets.size());
  for (int i = 0; i < iterations; ++i) {
    const db::IterationRecord record = synthetic.step();
    const auto start = Clock::now();
    const db::IterationAck ack = store->append_iteration(id, record, synthetic.model());
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (only_snapshots && !ack.snapshot_written) continue;
    const auto n = static_cast<int>(synthetic.model().sample_count());
    for (std::size_t t = 0; t < targets.size(); ++t) {
      if (std::abs(n - targets[t]) <= 10) times[t].push_back(ms);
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
  }
  const std::string path = args.dir + "/affmap-store-bench.db";
  const std::vector<int> targets = {10, 100, 400};
  // 470 iterations: 400 samples are reached (one iteration in 7 learns nothing).
  const int iterations = 470;

  db::StoreOptions policy;  // defaults: snapshot every 10
  const auto with_policy = run(path, policy, iterations, targets, false);
  db::StoreOptions every = policy;
  every.snapshot_every = 1;
  const auto with_snapshot = run(path, every, iterations, targets, true);

  // Size of a 400-iteration run with the defaults, after the store is closed.
  run(path, policy, 400, {}, false);
  const std::uintmax_t size = file_size(path);
  std::filesystem::remove(path);

  nlohmann::json out = {{"synchronous", "FULL"}, {"dir", args.dir}, {"commits", nlohmann::json::array()}};
  std::printf("store commit, synchronous=FULL, on %s\n", args.dir.c_str());
  std::printf("%8s  %22s  %26s\n", "samples", "median ms (K=10 policy)", "median ms (with snapshot)");
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const double a = median(with_policy[t]), b = median(with_snapshot[t]);
    std::printf("%8d  %22.3f  %26.3f\n", targets[t], a, b);
    out["commits"].push_back({{"samples", targets[t]},
                              {"median_ms_policy", a},
                              {"commits_policy", with_policy[t].size()},
                              {"median_ms_with_snapshot", b},
                              {"commits_with_snapshot", with_snapshot[t].size()}});
  }
  std::printf("file after 400 iterations (48-d, no scenes): %.2f MB\n", static_cast<double>(size) / 1e6);
  out["db_bytes_400_iterations"] = size;
  if (!args.out.empty()) std::ofstream(args.out) << out.dump(2) << "\n";
  return 0;
}
