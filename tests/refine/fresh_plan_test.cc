#include "core/refine/fresh_plan.h"

#include <thread>

#include <gtest/gtest.h>

#include "core/refine/path_validation.h"
#include "tests/roadmap/fake_worlds.h"

namespace taskseq::refine {
namespace {

using roadmap::testing::WallWorld;

// A point in [-2, 2]^2 with a wall at x = 0 and a gap at y = 1.5.
struct WallCell {
  kinematics::JointSpace space = kinematics::JointSpace::Symmetric(2, 2.0);
  WallWorld world{0.0, 0.1, 1.5, 0.2};
  collision::MotionChecker motion{space, world, 0.01};
};

TEST(FreshPlanTest, FindsAValidPathThroughTheGap) {
  const WallCell cell;
  const FreshPlan plan =
      PlanFresh(Eigen::Vector2d(-1, 0), Eigen::Vector2d(1, 0), cell.motion, {.seed = 3});
  ASSERT_TRUE(plan.found());
  EXPECT_FALSE(plan.time_limit_hit);
  EXPECT_EQ(WhyPathInvalid(plan.path, cell.motion), "");
  EXPECT_TRUE(plan.path.front().isApprox(Eigen::Vector2d(-1, 0)));
  EXPECT_TRUE(plan.path.back().isApprox(Eigen::Vector2d(1, 0)));
}

TEST(FreshPlanTest, SameSeedSamePathAlsoWhenPlansRunAtOnce) {
  const WallCell cell;
  const FreshPlanOptions options{.max_iterations = 1000, .time_limit_s = 60.0, .seed = 7};
  const FreshPlan alone =
      PlanFresh(Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1), cell.motion, options);
  ASSERT_TRUE(alone.found());
  // Concurrent plans share no generator and no lock: each gives what it gives alone.
  std::vector<FreshPlan> concurrent(4);
  std::vector<std::thread> threads;
  for (FreshPlan& plan : concurrent) {
    threads.emplace_back([&] {
      plan = PlanFresh(Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1), cell.motion, options);
    });
  }
  for (std::thread& t : threads) t.join();
  for (const FreshPlan& plan : concurrent) {
    ASSERT_EQ(plan.path.size(), alone.path.size());
    for (size_t i = 0; i < plan.path.size(); ++i) EXPECT_EQ(plan.path[i], alone.path[i]);
  }
}

TEST(FreshPlanTest, TheIterationBoundEndsTheSearch) {
  const kinematics::JointSpace space = kinematics::JointSpace::Symmetric(2, 2.0);
  const WallWorld closed(0.0, 0.1, 0.0, 0.0);  // No gap: no path.
  const collision::MotionChecker motion(space, closed, 0.01);
  const FreshPlan plan = PlanFresh(Eigen::Vector2d(-1, 0), Eigen::Vector2d(1, 0), motion,
                                   {.max_iterations = 200, .time_limit_s = 60.0, .seed = 1});
  EXPECT_FALSE(plan.found());
  EXPECT_FALSE(plan.time_limit_hit);
}

TEST(FreshPlanTest, ContinuousJointsWrapTheShortWay) {
  // Joint 0 is continuous; a wall at 0 < q0 < 3 blocks the long way from 3 to -3 (the
  // short way crosses pi).
  auto space = kinematics::JointSpace::Create({{"a", kinematics::JointType::kContinuous, 0, 0},
                                               {"b", kinematics::JointType::kRevolute, -1, 1}});
  ASSERT_TRUE(space.ok());
  const WallWorld wall(1.5, 1.4, 0.0, 0.0);
  const collision::MotionChecker motion(*space, wall, 0.01);
  const Eigen::Vector2d q_a(3.0, 0.0);
  const Eigen::Vector2d q_b(-3.0, 0.0);
  const FreshPlan plan = PlanFresh(q_a, q_b, motion, {.seed = 2});
  ASSERT_TRUE(plan.found());
  EXPECT_EQ(WhyPathInvalid(plan.path, motion), "");
  EXPECT_LT(space->PathLength(plan.path), 1.0);  // 2pi - 6 = 0.28 the short way.
}

}  // namespace
}  // namespace taskseq::refine
