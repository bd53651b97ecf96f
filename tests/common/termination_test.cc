#include "core/common/termination.h"

#include <cmath>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

namespace taskseq::common {
namespace {

TEST(TerminationTest, DefaultNeverStops) {
  const Termination t;
  EXPECT_EQ(t.Check(), StopReason::kNone);
  EXPECT_TRUE(std::isinf(t.SecondsLeft()));
}

TEST(TerminationTest, CopiesShareTheCancelFlag) {
  const Termination t;
  const Termination copy = t;  // NOLINT(performance-unnecessary-copy-initialization)
  copy.Cancel();
  EXPECT_EQ(t.Check(), StopReason::kCancelled);
}

TEST(TerminationTest, DeadlinePassesAsBudget) {
  const Termination t = Termination::After(0.0);
  EXPECT_EQ(t.Check(), StopReason::kBudget);
  EXPECT_EQ(Termination::After(3600).Check(), StopReason::kNone);
  EXPECT_EQ(Termination::After(std::numeric_limits<double>::infinity()).Check(), StopReason::kNone);
}

TEST(TerminationTest, StopTokenCancels) {
  std::stop_source source;
  const Termination t = Termination::FromStopToken(source.get_token());
  EXPECT_FALSE(t.ShouldStop());
  source.request_stop();
  EXPECT_EQ(t.Check(), StopReason::kCancelled);
}

TEST(TerminationTest, AnyCombinesAndPrefersCancel) {
  const Termination cancel;
  const Termination budget = Termination::After(0.0);
  const Termination any = Termination::Any(cancel, budget);
  EXPECT_EQ(any.Check(), StopReason::kBudget);
  cancel.Cancel();
  EXPECT_EQ(any.Check(), StopReason::kCancelled);
  EXPECT_EQ(Termination::Any(Termination(), Termination::After(100)).SecondsLeft() <= 100, true);
}

TEST(TerminationTest, CancelFromAnotherThreadIsSeen) {
  const Termination t;
  std::thread worker([t] { t.Cancel(); });
  worker.join();
  EXPECT_TRUE(t.ShouldStop());
}

}  // namespace
}  // namespace taskseq::common
