#pragma once
/// @file
/// A strided parallel loop on a few std::threads: worker t runs items t,
/// t + T, t + 2T, ... so that each item is handled exactly once and results
/// written per item do not depend on the thread count.

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace affmap::engine::perception::internal {

/// Calls make_worker() once per thread, on the calling thread and in thread
/// order (so it may record per-thread state without locking), then runs
/// worker(i) for each i in [0, n) on the threads. Joins before returning.
template <typename MakeWorker>
void parallel_for(std::size_t n, int threads, MakeWorker make_worker) {
  const std::size_t t_count =
      std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), n));
  std::vector<decltype(make_worker())> workers;
  for (std::size_t t = 0; t < t_count; ++t) workers.push_back(make_worker());
  auto run = [&](std::size_t first) {
    for (std::size_t i = first; i < n; i += t_count) workers[first](i);
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < t_count; ++t) pool.emplace_back(run, t);
  run(0);
  for (auto& th : pool) th.join();
}

}  // namespace affmap::engine::perception::internal
