#include "core/common/parallel_for.h"

#include <atomic>
#include <vector>

#include <gtest/gtest.h>

namespace taskseq::common {
namespace {

TEST(ParallelForTest, EveryIndexOnceOnWorkersNumberedBelowTheThreadCount) {
  for (int threads : {0, 1, 2, 5}) {
    std::vector<std::atomic<int>> calls(1000);
    std::atomic<int> bad_worker{0};
    const int workers = ResolveThreads(threads, 1000);
    ParallelFor(1000, threads, [&](int i, int worker) {
      calls[i].fetch_add(1);
      if (worker < 0 || worker >= workers) bad_worker.fetch_add(1);
    });
    for (const auto& c : calls) EXPECT_EQ(c.load(), 1);
    EXPECT_EQ(bad_worker.load(), 0);
  }
}

TEST(ParallelForTest, ThreadsAreBoundedByTheWork) {
  EXPECT_EQ(ResolveThreads(8, 3), 3);
  EXPECT_EQ(ResolveThreads(2, 0), 1);
  EXPECT_GE(ResolveThreads(0, 100), 1);
  int calls = 0;
  ParallelFor(0, 4, [&](int, int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace taskseq::common
