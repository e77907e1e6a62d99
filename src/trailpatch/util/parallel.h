// ParallelFor over [0, n) on `threads` std::threads. Work items must write to disjoint outputs
// indexed by i; then results do not depend on the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace trailpatch {

// threads <= 0 means std::thread::hardware_concurrency().
inline int ResolveThreads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

// Runs `worker` on `t` threads, the caller's one of them, joins them and rethrows `error`.
template <typename Worker>
void RunWorkers(int t, Worker&& worker, const std::exception_ptr& error) {
  std::vector<std::thread> pool;
  for (int k = 0; k < t - 1; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

template <typename Fn>
void ParallelFor(size_t n, int threads, Fn&& fn) {
  const int t = std::min<int>(ResolveThreads(threads), static_cast<int>(std::max<size_t>(n, 1)));
  if (t <= 1) {
    for (size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= n) return;
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(n);
      }
    }
  };
  RunWorkers(t, worker, error);
}

}  // namespace trailpatch
