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
    // The k nearest cut at a radius: the brute-force nearest, as many as lie within it.
    for (const double radius : {0.3, 0.8, 5.0}) {
      const auto cut = index.NearestWithin(q, 10, radius);
      size_t inside = 0;
      while (inside < 10 && brute[inside].first <= radius) ++inside;
      ASSERT_EQ(cut.size(), inside) << radius;
      for (size_t i = 0; i < inside; ++i) EXPECT_EQ(cut[i].index, brute[i].second);
    }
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
  EXPECT_EQ(index.NearestWithin(q, 10, 1.0).size(), 2u);
  EXPECT_EQ(index.NearestWithin(q, 1, 1.0).size(), 1u);
}

}  // namespace
}  // namespace taskseq::common
