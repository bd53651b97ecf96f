#include "core/common/point_index.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "core/common/random.h"

namespace taskseq::common {
namespace {

TEST(PointIndexTest, MatchesBruteForceIn6D) {
  Rng rng(11);
  const int n = 500;
  Eigen::MatrixXd points(6, n);
  for (int j = 0; j < n; ++j) {
    for (int d = 0; d < 6; ++d) points(d, j) = rng.Uniform(-1, 1);
  }
  const PointIndex index(points);
  EXPECT_EQ(index.size(), n);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(6);
    for (int d = 0; d < 6; ++d) q[d] = rng.Uniform(-1, 1);
    std::vector<std::pair<double, int>> brute;
    for (int j = 0; j < n; ++j) brute.emplace_back((points.col(j) - q).norm(), j);
    std::sort(brute.begin(), brute.end());
    const auto nearest = index.Nearest(q, 10);
    ASSERT_EQ(nearest.size(), 10u);
    for (int i = 0; i < 10; ++i) {
      EXPECT_EQ(nearest[i].index, brute[i].second);
      EXPECT_NEAR(nearest[i].distance, brute[i].first, 1e-12);
    }
    const double r = 0.8;
    const auto within = index.WithinRadius(q, r);
    const auto count =
        std::count_if(brute.begin(), brute.end(), [&](const auto& b) { return b.first <= r; });
    EXPECT_EQ(static_cast<long>(within.size()), count);
  }
}

TEST(PointIndexTest, RadiusIsInclusive) {
  Eigen::MatrixXd points(1, 3);
  points << 0.0, 1.0, 2.0;
  const PointIndex index(points);
  Eigen::VectorXd q(1);
  q << 0.0;
  EXPECT_EQ(index.WithinRadius(q, 1.0).size(), 2u);
  EXPECT_EQ(index.Nearest(q, 10).size(), 3u);
}

}  // namespace
}  // namespace taskseq::common
