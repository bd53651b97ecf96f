#include "core/geometry/point_tour.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include <gtest/gtest.h>

#include "core/common/random.h"

namespace taskseq::geometry {
namespace {

std::vector<Eigen::Vector3d> RandomPoints(int m, uint64_t seed) {
  common::Rng rng(seed);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < m; ++i) {
    points.emplace_back(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(0, 0.5));
  }
  return points;
}

bool IsPermutation(std::vector<int> order, int m) {
  std::sort(order.begin(), order.end());
  std::vector<int> all(m);
  std::iota(all.begin(), all.end(), 0);
  return order == all;
}

// The optimum by enumerating every order that starts at point 0.
double BruteForceLength(const std::vector<Eigen::Vector3d>& points) {
  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    best = std::min(best, ClosedTourLength(points, order));
  } while (std::next_permutation(order.begin() + 1, order.end()));
  return best;
}

TEST(PointTourTest, FindsTheOptimumOfSmallRandomSets) {
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const auto points = RandomPoints(9, seed);
    const auto order = SolvePointTour(points, 4, {}, {});
    ASSERT_TRUE(order.ok()) << order.status();
    ASSERT_TRUE(IsPermutation(*order, 9));
    EXPECT_EQ(order->front(), 4);
    EXPECT_NEAR(ClosedTourLength(points, *order), BruteForceLength(points), 1e-9) << seed;
  }
}

// Points on a circle, shuffled: the optimum is the polygon, which the tour must find.
TEST(PointTourTest, ShuffledCircleGivesThePolygon) {
  const int m = 300;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < m; ++i) {
    const double a = 2 * std::numbers::pi * i / m;
    points.emplace_back(std::cos(a), std::sin(a), 0.3);
  }
  common::Rng rng(3);
  for (int i = m - 1; i > 0; --i) std::swap(points[i], points[rng.Below(i + 1)]);
  const auto order = SolvePointTour(points, -1, {}, {});
  ASSERT_TRUE(order.ok());
  ASSERT_TRUE(IsPermutation(*order, m));
  EXPECT_NEAR(ClosedTourLength(points, *order), 2 * m * std::sin(std::numbers::pi / m), 1e-9);
}

// A 20 x 20 grid of spacing 1 has an optimum of 400; a nearest-neighbour tour is far longer.
TEST(PointTourTest, GridTourIsWithinOnePercentOfTheOptimum) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) points.emplace_back(i, j, 0.0);
  }
  common::Rng rng(5);
  for (size_t i = points.size() - 1; i > 0; --i) std::swap(points[i], points[rng.Below(i + 1)]);
  const auto order = SolvePointTour(points, 0, {}, {});
  ASSERT_TRUE(order.ok());
  ASSERT_TRUE(IsPermutation(*order, 400));
  EXPECT_LE(ClosedTourLength(points, *order), 404.0);
}

TEST(PointTourTest, SameSeedSameTourAndKicksPay) {
  const auto points = RandomPoints(500, 11);
  const auto a = SolvePointTour(points, 0, {}, {});
  const auto b = SolvePointTour(points, 0, {}, {});
  PointTourOptions no_kicks;
  no_kicks.kicks_per_point = 0;
  const auto local = SolvePointTour(points, 0, no_kicks, {});
  ASSERT_TRUE(a.ok() && b.ok() && local.ok());
  EXPECT_EQ(*a, *b);
  ASSERT_TRUE(IsPermutation(*local, 500));
  EXPECT_LT(ClosedTourLength(points, *a), 0.99 * ClosedTourLength(points, *local));
}

// Tasks repeated a micrometre apart (a job that lists each pose several times).
TEST(PointTourTest, NearDuplicatesCostWhatTheDistinctPointsDo) {
  const auto distinct = RandomPoints(40, 21);
  std::vector<Eigen::Vector3d> repeated;
  for (const Eigen::Vector3d& p : distinct) {
    for (int copy = 0; copy < 5; ++copy)
      repeated.emplace_back(p + Eigen::Vector3d(1e-6 * copy, 0, 0));
  }
  const auto once = SolvePointTour(distinct, 0, {}, {});
  const auto five = SolvePointTour(repeated, 0, {}, {});
  ASSERT_TRUE(once.ok() && five.ok());
  ASSERT_TRUE(IsPermutation(*five, 200));
  // Copies crowd each other's neighbour lists, which costs a little, never much.
  EXPECT_LT(ClosedTourLength(repeated, *five), 1.01 * ClosedTourLength(distinct, *once));
}

TEST(PointTourTest, TinySetsBadStartAndCancellation) {
  for (int m = 0; m <= 4; ++m) {
    const auto order = SolvePointTour(RandomPoints(m, 2), m > 0 ? m - 1 : -1, {}, {});
    ASSERT_TRUE(order.ok()) << m;
    EXPECT_TRUE(IsPermutation(*order, m));
    if (m > 0) {
      EXPECT_EQ(order->front(), m - 1);
    }
  }
  EXPECT_EQ(SolvePointTour(RandomPoints(5, 2), 5, {}, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  common::Termination stop;
  stop.Cancel();
  EXPECT_EQ(SolvePointTour(RandomPoints(100, 2), 0, {}, stop).status().code(),
            absl::StatusCode::kCancelled);
}

}  // namespace
}  // namespace taskseq::geometry
