#include "core/sequencing/leg_cache.h"

#include <gtest/gtest.h>

namespace taskseq::sequencing {
namespace {

Eigen::VectorXd Q(double a, double b) { return Eigen::Vector2d(a, b); }

TEST(LegCacheTest, FindsByExactConfigurationsAndTagAndKeepsTheFirst) {
  LegCache cache;
  roadmap::CostEstimate estimate;
  estimate.cost = 1.5;
  estimate.path = {Q(0, 0), Q(1, 1)};
  cache.PutEstimate(Q(0, 0), Q(1, 1), "t", estimate);
  EXPECT_EQ(cache.FindEstimate(Q(0, 0), Q(1, 1), "t")->cost, 1.5);
  EXPECT_FALSE(cache.FindEstimate(Q(0, 0), Q(1, 1 + 1e-12), "t"));
  EXPECT_FALSE(cache.FindEstimate(Q(0, 0), Q(1, 1), "u"));
  EXPECT_FALSE(cache.FindEstimate(Q(1, 1), Q(0, 0), "t"));  // Ordered: a to b.
  roadmap::CostEstimate other = estimate;
  other.cost = 9.0;
  cache.PutEstimate(Q(0, 0), Q(1, 1), "t", other);
  EXPECT_EQ(cache.FindEstimate(Q(0, 0), Q(1, 1), "t")->cost, 1.5);
  cache.PutRefined(Q(0, 0), Q(1, 1), "t", {{Q(0, 0), Q(1, 1)}, 1.4});
  EXPECT_EQ(cache.FindRefined(Q(0, 0), Q(1, 1), "t")->cost, 1.4);
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_EQ(cache.hits(), 3);
  EXPECT_EQ(cache.misses(), 3);
}

TEST(LegCacheTest, PastItsSizeItEmptiesAndRelearns) {
  LegCache cache(/*max_bytes=*/2000);
  RefinedLeg leg;
  for (int i = 0; i < 20; ++i) leg.path.push_back(Q(i, i));
  for (int i = 0; i < 10; ++i) cache.PutRefined(Q(i, 0), Q(0, i), "t", leg);
  EXPECT_LE(cache.memory_bytes(), 2000u);
  EXPECT_GE(cache.size(), 1u);
  EXPECT_TRUE(cache.FindRefined(Q(9, 0), Q(0, 9), "t"));  // The newest is kept.
}

}  // namespace
}  // namespace taskseq::sequencing
