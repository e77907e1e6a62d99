// OrderedParallelFor: items [0, n) produced on `threads` threads and consumed one at a time in
// index order as soon as their predecessors are, with at most `window` items produced but not yet
// consumed (bounded memory whatever n is). What is consumed, and in which order, does not depend
// on the thread count; only when it happens does.
#pragma once

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "trailpatch/util/parallel.h"

namespace trailpatch {

// produce(i) -> T runs concurrently for different i; consume(i, T&&) runs under a lock, one
// item at a time, in increasing i. The first exception of either stops the loop (items already
// consumed stay consumed) and is rethrown. window 0: 4 per thread.
template <typename T, typename Produce, typename Consume>
void OrderedParallelFor(size_t n, int threads, size_t window, Produce&& produce, Consume&& consume) {
  const int t = std::min<int>(ResolveThreads(threads), static_cast<int>(std::max<size_t>(n, 1)));
  if (window == 0) window = 4 * static_cast<size_t>(t);
  if (t <= 1) {
    for (size_t i = 0; i < n; ++i) consume(i, produce(i));
    return;
  }
  std::mutex mutex;
  std::condition_variable room;  // A slot was consumed (or the loop stopped).
  std::vector<std::optional<T>> ring(window);
  size_t next_claim = 0, next_consume = 0;
  bool consuming = false, stop = false;
  std::exception_ptr error;
  auto fail = [&](std::unique_lock<std::mutex>& lock) {
    if (!lock.owns_lock()) lock.lock();
    if (!error) error = std::current_exception();
    stop = true;
    room.notify_all();
  };
  auto worker = [&] {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      room.wait(lock, [&] { return stop || next_claim >= n || next_claim < next_consume + window; });
      if (stop || next_claim >= n) return;
      const size_t i = next_claim++;
      lock.unlock();
      try {
        T item = produce(i);
        lock.lock();
        ring[i % window] = std::move(item);
      } catch (...) {
        fail(lock);
        return;
      }
      if (consuming) continue;  // The thread consuming will reach item i.
      consuming = true;
      while (!stop && next_consume < n && ring[next_consume % window]) {
        T ready = std::move(*ring[next_consume % window]);
        ring[next_consume % window].reset();
        const size_t k = next_consume;
        lock.unlock();
        try {
          consume(k, std::move(ready));
        } catch (...) {
          fail(lock);
          consuming = false;
          return;
        }
        lock.lock();
        ++next_consume;
        room.notify_all();
      }
      consuming = false;
    }
  };
  RunWorkers(t, worker, error);
}

}  // namespace trailpatch
