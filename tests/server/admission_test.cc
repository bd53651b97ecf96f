#include "server/admission.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace taskseq::server {
namespace {

TEST(AdmissionTest, RunsUpToItsBoundQueuesUpToItsBoundRefusesTheRest) {
  Admission admission(1, 1);
  const auto never = [] { return false; };
  ASSERT_TRUE(admission.Acquire(never).ok());
  EXPECT_EQ(admission.running(), 1);
  std::atomic<bool> second_in{false};
  std::thread waiter([&] {
    ASSERT_TRUE(admission.Acquire(never).ok());
    second_in = true;
  });
  while (admission.queued() == 0) std::this_thread::yield();
  // Running 1 and queued 1: a third is refused at once.
  EXPECT_EQ(admission.Acquire(never).code(), absl::StatusCode::kResourceExhausted);
  EXPECT_FALSE(second_in.load());
  admission.Release();
  waiter.join();
  EXPECT_TRUE(second_in.load());
  EXPECT_EQ(admission.running(), 1);
  EXPECT_EQ(admission.queued(), 0);
  admission.Release();
  EXPECT_EQ(admission.running(), 0);
}

TEST(AdmissionTest, AWaiterThatIsCancelledLeavesTheQueue) {
  Admission admission(1, 4);
  ASSERT_TRUE(admission.Acquire([] { return false; }).ok());
  std::atomic<bool> cancel{false};
  absl::Status waited;
  std::thread waiter([&] { waited = admission.Acquire([&] { return cancel.load(); }); });
  while (admission.queued() == 0) std::this_thread::yield();
  cancel = true;
  waiter.join();
  EXPECT_EQ(waited.code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(admission.queued(), 0);
  EXPECT_EQ(admission.running(), 1);
  admission.Release();
}

TEST(AdmissionTest, WaitersAreToldTheirPlaceAndAdmittedInTheOrderTheyCame) {
  Admission admission(1, 8);
  const auto never = [] { return false; };
  ASSERT_TRUE(admission.Acquire(never).ok());
  constexpr int kWaiters = 4;
  std::vector<int> positions(kWaiters, 0);
  std::vector<int> admitted;
  std::mutex admitted_mutex;
  std::vector<std::thread> waiters;
  for (int i = 0; i < kWaiters; ++i) {
    // One at a time, so that the order they came in is known.
    waiters.emplace_back([&, i] {
      ASSERT_TRUE(admission.Acquire(never, [&](int position) { positions[i] = position; }).ok());
      {
        const std::lock_guard<std::mutex> lock(admitted_mutex);
        admitted.push_back(i);
      }
      admission.Release();
    });
    while (admission.queued() < i + 1) std::this_thread::yield();
  }
  EXPECT_EQ(positions, (std::vector<int>{1, 2, 3, 4}));
  admission.Release();
  for (std::thread& t : waiters) t.join();
  EXPECT_EQ(admitted, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(admission.running(), 0);
  EXPECT_EQ(admission.queued(), 0);
}

TEST(AdmissionTest, ANewcomerQueuesBehindAWaiterEvenWhenASlotIsFree) {
  Admission admission(1, 4);
  const auto never = [] { return false; };
  ASSERT_TRUE(admission.Acquire(never).ok());
  std::atomic<bool> waiter_in{false};
  std::atomic<bool> let_go{false};
  std::thread waiter([&] {
    ASSERT_TRUE(admission.Acquire(never).ok());
    waiter_in = true;
    while (!let_go.load()) std::this_thread::yield();
    admission.Release();
  });
  while (admission.queued() == 0) std::this_thread::yield();
  admission.Release();
  // Whether or not the waiter has woken yet, the freed slot is its: the newcomer waits.
  int newcomer_position = 0;
  std::thread newcomer([&] {
    ASSERT_TRUE(admission.Acquire(never, [&](int position) { newcomer_position = position; }).ok());
    EXPECT_TRUE(waiter_in.load());
    admission.Release();
  });
  // The waiter is in and the newcomer waits behind it: only now may the waiter leave.
  while (!waiter_in.load() || admission.queued() != 1) std::this_thread::yield();
  let_go = true;
  waiter.join();
  newcomer.join();
  EXPECT_GE(newcomer_position, 1);  // it queued: 2 if the waiter had not woken yet
  EXPECT_EQ(admission.running(), 0);
}

// Shutting down: once closed, newcomers are refused at once, while what runs or waits goes
// on; WaitUntilIdle returns when the last of it is done, or at its deadline.
TEST(AdmissionTest, ClosedItRefusesNewcomersAndWaitsForWhatItHolds) {
  Admission admission(1, 4);
  const auto never = [] { return false; };
  ASSERT_TRUE(admission.Acquire(never).ok());
  std::thread waiter([&] {
    ASSERT_TRUE(admission.Acquire(never).ok());
    admission.Release();
  });
  while (admission.queued() == 0) std::this_thread::yield();
  admission.Close();
  const absl::Status refused = admission.Acquire(never);
  EXPECT_EQ(refused.code(), absl::StatusCode::kUnavailable) << refused;
  EXPECT_FALSE(
      admission.WaitUntilIdle(std::chrono::steady_clock::now() + std::chrono::milliseconds(20)));
  admission.Release();  // the waiter runs and leaves
  EXPECT_TRUE(admission.WaitUntilIdle(std::chrono::steady_clock::now() + std::chrono::seconds(30)));
  waiter.join();
  EXPECT_EQ(admission.running(), 0);
  EXPECT_EQ(admission.queued(), 0);
}

}  // namespace
}  // namespace taskseq::server
