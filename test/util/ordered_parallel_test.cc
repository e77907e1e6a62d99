#include "trailpatch/util/ordered_parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace trailpatch {
namespace {

// Items are consumed in index order whatever the threads, and never more than `window` are
// waiting (produced, not consumed): the memory bound of streamed runs.
TEST(OrderedParallelFor, ConsumesInOrderWithinTheWindow) {
  for (int threads : {1, 2, 5}) {
    std::vector<size_t> order;
    std::atomic<int> pending{0};
    int most_pending = 0;
    OrderedParallelFor<size_t>(
        200, threads, 6,
        [&](size_t i) {
          // Uneven work, so later items often finish first.
          std::this_thread::sleep_for(std::chrono::microseconds((i * 7919) % 300));
          ++pending;
          return i * i;
        },
        [&](size_t i, size_t&& v) {
          most_pending = std::max(most_pending, pending.load());
          --pending;
          EXPECT_EQ(v, i * i);
          order.push_back(i);
        });
    ASSERT_EQ(order.size(), 200u) << threads;
    for (size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], i);
    EXPECT_LE(most_pending, 6) << threads;
  }
}

// A throwing item stops the loop: everything before it that was consumed stays, in order, and the
// exception reaches the caller.
TEST(OrderedParallelFor, FirstErrorStopsAndIsRethrown) {
  for (int threads : {1, 3}) {
    std::vector<size_t> order;
    EXPECT_THROW(OrderedParallelFor<int>(
                     100, threads, 0,
                     [&](size_t i) {
                       if (i == 40) throw std::runtime_error("bad item");
                       return static_cast<int>(i);
                     },
                     [&](size_t i, int&&) { order.push_back(i); }),
                 std::runtime_error);
    EXPECT_LE(order.size(), 40u);
    for (size_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], i);
  }
  std::vector<size_t> consumed;
  EXPECT_THROW(OrderedParallelFor<int>(
                   50, 2, 4, [](size_t i) { return static_cast<int>(i); },
                   [&](size_t i, int&&) {
                     if (i == 10) throw std::runtime_error("disk full");
                     consumed.push_back(i);
                   }),
               std::runtime_error);
  EXPECT_EQ(consumed.size(), 10u);
}

TEST(OrderedParallelFor, NothingToDo) {
  int calls = 0;
  OrderedParallelFor<int>(0, 4, 0, [&](size_t) { return ++calls; }, [&](size_t, int&&) { ++calls; });
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace trailpatch
