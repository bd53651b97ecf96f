#include "core/common/parallel_for.h"

#include <atomic>
#include <chrono>
#include <new>
#include <thread>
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
  // Ten thousand asked for: at most kMaxThreads started (the system's limit once aborted it).
  EXPECT_EQ(ResolveThreads(10000, 100000), kMaxThreads);
}

TEST(ParallelForTest, AnExceptionInAWorkerComesBackToTheCallerAndStopsTheRest) {
  // Indices after the throwing one wait until it has thrown and then take a millisecond each,
  // so a worker the scheduler holds back between taking index 10 and stopping the rest cannot
  // let the other run through everything (a loaded machine did that once). The waits are
  // bounded, so a broken stop fails in about two seconds rather than hanging.
  constexpr int kCount = 2000;
  std::atomic<int> calls{0};
  std::atomic<bool> thrown{false};
  EXPECT_THROW(ParallelFor(kCount, 2,
                           [&](int i, int /*worker*/) {
                             calls.fetch_add(1);
                             if (i == 10) {
                               thrown.store(true);
                               throw std::bad_alloc();
                             }
                             if (i < 10) return;
                             const auto give_up =
                                 std::chrono::steady_clock::now() + std::chrono::seconds(5);
                             while (!thrown.load() && std::chrono::steady_clock::now() < give_up) {
                               std::this_thread::yield();
                             }
                             std::this_thread::sleep_for(std::chrono::milliseconds(1));
                           }),
               std::bad_alloc);
  EXPECT_LT(calls.load(), kCount / 2);
  // The pool is usable afterwards.
  std::atomic<int> after{0};
  ParallelFor(100, 2, [&](int, int) { after.fetch_add(1); });
  EXPECT_EQ(after.load(), 100);
}

}  // namespace
}  // namespace taskseq::common
