#include "core/common/memory_budget.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace taskseq::common {
namespace {

constexpr double kMiB = 1024.0 * 1024.0;

TEST(MemoryBudgetTest, UnlimitedCountsEverything) {
  MemoryBudget budget;
  EXPECT_TRUE(budget.Charge(1e15, "a lot").ok());
  EXPECT_EQ(budget.used_bytes(), 1e15);
  EXPECT_EQ(budget.limit_bytes(), 0.0);
}

TEST(MemoryBudgetTest, RefusesPastTheLimitAndNamesWhat) {
  MemoryBudget budget(100 * kMiB);
  ASSERT_TRUE(budget.Charge(60 * kMiB, "roadmap").ok());
  const absl::Status refused = budget.Charge(50 * kMiB, "configuration pairs");
  EXPECT_EQ(refused.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(std::string(refused.message()),
            "memory: configuration pairs would need about 50 MiB more than the 60 MiB already "
            "in use, over this job's limit of 100 MiB");
  EXPECT_EQ(budget.used_bytes(), 60 * kMiB);  // Nothing added by a refused charge.
  EXPECT_TRUE(budget.Charge(40 * kMiB, "the rest").ok());
}

TEST(MemoryBudgetTest, ReleaseMakesRoomAndPeakRemembers) {
  MemoryBudget budget(10 * kMiB);
  ASSERT_TRUE(budget.Charge(8 * kMiB, "matrix").ok());
  EXPECT_FALSE(budget.Charge(4 * kMiB, "second matrix").ok());
  budget.Release(8 * kMiB);
  EXPECT_TRUE(budget.Charge(4 * kMiB, "second matrix").ok());
  EXPECT_EQ(budget.peak_bytes(), 8 * kMiB);
  EXPECT_EQ(budget.used_bytes(), 4 * kMiB);
}

TEST(MemoryBudgetTest, NonFiniteChargesAreRefusedUnderALimit) {
  MemoryBudget budget(kMiB);
  EXPECT_FALSE(budget.Charge(std::nan(""), "nan").ok());
  EXPECT_FALSE(budget.Charge(INFINITY, "inf").ok());
  EXPECT_EQ(budget.used_bytes(), 0.0);
}

}  // namespace
}  // namespace taskseq::common

namespace taskseq::common {
namespace {

TEST(ScopedChargeTest, GivesItsChargeBackWhenItGoesAndOnlyOnce) {
  MemoryBudget memory(100.0);
  {
    auto charge = ScopedCharge::Make(memory, 60.0, "a");
    ASSERT_TRUE(charge.ok());
    EXPECT_EQ(memory.used_bytes(), 60.0);
    EXPECT_EQ(ScopedCharge::Make(memory, 60.0, "b").status().code(),
              absl::StatusCode::kResourceExhausted);
    ScopedCharge moved = *std::move(charge);
    EXPECT_EQ(memory.used_bytes(), 60.0);
  }
  EXPECT_EQ(memory.used_bytes(), 0.0);
  EXPECT_EQ(memory.peak_bytes(), 60.0);
}

}  // namespace
}  // namespace taskseq::common
