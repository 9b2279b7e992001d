// Work splitting for the scan module (private to scan/).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace furrow::scan::detail {

inline int thread_count(int requested) {
  if (requested > 0) return std::min(requested, 64);
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : int(std::min(hw, 64u));
}

// Runs body(begin, end, worker) over [0, n) in chunks of `grain`, handed out dynamically so
// uneven chunks still balance. worker is in [0, threads).
template <class Body>
void parallel_for(size_t n, size_t grain, int threads, Body&& body) {
  if (n == 0) return;
  grain = std::max<size_t>(grain, 1);
  const int workers = int(std::min<size_t>(size_t(thread_count(threads)), (n + grain - 1) / grain));
  if (workers <= 1) {
    body(size_t(0), n, 0);
    return;
  }
  std::atomic<size_t> next{0};
  auto run = [&](int worker) {
    for (;;) {
      const size_t begin = next.fetch_add(grain);
      if (begin >= n) break;
      body(begin, std::min(n, begin + grain), worker);
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(size_t(workers - 1));
  for (int w = 1; w < workers; ++w) pool.emplace_back(run, w);
  run(0);
  for (std::thread& t : pool) t.join();
}

}  // namespace furrow::scan::detail
