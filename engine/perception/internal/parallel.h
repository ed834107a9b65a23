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

/// Calls make_worker() once per thread to get that thread's callable, then
/// callable(i) for each i in [0, n). Joins before returning.
template <typename MakeWorker>
void parallel_for(std::size_t n, int threads, MakeWorker make_worker) {
  const std::size_t t_count =
      std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), n));
  auto run = [&](std::size_t first) {
    auto worker = make_worker();
    for (std::size_t i = first; i < n; i += t_count) worker(i);
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < t_count; ++t) pool.emplace_back(run, t);
  run(0);
  for (auto& th : pool) th.join();
}

}  // namespace affmap::engine::perception::internal
