#include "core/common/stop_status.h"

#include <gtest/gtest.h>

namespace taskseq::common {
namespace {

TEST(StopStatusTest, OneCodePerReasonNamingTheWork) {
  EXPECT_TRUE(StopStatus(StopReason::kNone, "gtsp").ok());
  const absl::Status cancelled = StopStatus(StopReason::kCancelled, "refine");
  EXPECT_EQ(cancelled.code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(cancelled.message(), "refine: cancelled");
  const absl::Status late = StopStatus(StopReason::kBudget, "roadmap");
  EXPECT_EQ(late.code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(late.message(), "roadmap: the deadline passed");
  const Termination stop;
  EXPECT_TRUE(StopStatus(stop, "ik").ok());
  stop.Cancel();
  EXPECT_EQ(StopStatus(stop, "ik").code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(StopStatus(Termination::After(0.0), "ik").code(), absl::StatusCode::kDeadlineExceeded);
}

}  // namespace
}  // namespace taskseq::common
