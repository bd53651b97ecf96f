#include "server/admission.h"

#include <atomic>
#include <thread>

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

}  // namespace
}  // namespace taskseq::server
