#include "dltsync/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>
#include <vector>

namespace dltsync {
namespace {

TEST(ParallelFor, CallsEveryItemOnceWithAWorkerInRange) {
  for (unsigned workers : {1u, 2u, 4u}) {
    std::vector<std::atomic<int>> calls(1000);
    std::atomic<bool> worker_in_range{true};
    ParallelFor(
        calls.size(),
        [&](size_t i, unsigned worker) {
          ++calls[i];
          if (worker >= workers) worker_in_range = false;
        },
        workers);
    for (size_t i = 0; i < calls.size(); ++i) ASSERT_EQ(calls[i], 1) << i << " with " << workers << " workers";
    EXPECT_TRUE(worker_in_range) << workers;
  }
}

TEST(ParallelFor, OneWorkerIsTheCallingThreadInOrder) {
  std::vector<size_t> order;
  const std::thread::id caller = std::this_thread::get_id();
  bool on_caller = true;
  ParallelFor(
      5,
      [&](size_t i, unsigned) {
        order.push_back(i);
        on_caller &= std::this_thread::get_id() == caller;
      },
      1);
  EXPECT_EQ(order, (std::vector<size_t>{0, 1, 2, 3, 4}));
  EXPECT_TRUE(on_caller);
}

TEST(ParallelFor, NoItemsCallsNothing) {
  int calls = 0;
  ParallelFor(
      0, [&](size_t, unsigned) { ++calls; }, 4);
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace dltsync
