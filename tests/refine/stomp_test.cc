#include "core/refine/stomp.h"

#include <gtest/gtest.h>

#include "core/refine/path_validation.h"
#include "tests/refine/disk_cell.h"

namespace taskseq::refine {
namespace {

using testing::DiskCell;

TEST(StompTest, ShortensADetourAroundTheDisk) {
  const DiskCell cell;
  const std::vector<Eigen::VectorXd> detour = {Eigen::Vector2d(-1, 0), Eigen::Vector2d(-1, 1.5),
                                               Eigen::Vector2d(1, 1.5), Eigen::Vector2d(1, 0)};
  const StompResult result = SmoothPath(detour, cell.fine, cell.fine);
  EXPECT_TRUE(result.improved);
  EXPECT_LT(result.length, cell.space.PathLength(detour) - 0.5);
  EXPECT_EQ(WhyPathInvalid(result.path, cell.fine), "");
}

TEST(StompTest, ASearchThatFindsNothingShorterEndsAfterItsStallIterations) {
  // A straight leg beside the disk: no trajectory is shorter, so every iteration past the
  // stall count would be spent for nothing.
  const DiskCell cell;
  const std::vector<Eigen::VectorXd> straight = {Eigen::Vector2d(-1, 1), Eigen::Vector2d(0, 1),
                                                 Eigen::Vector2d(1, 1)};
  long checks[2] = {0, 0};
  for (const int stall : {3, 40}) {
    StompOptions options;
    options.stall_iterations = stall;
    const long before = cell.world.num_checks();
    const StompResult result = SmoothPath(straight, cell.fine, cell.fine, options);
    checks[stall == 3 ? 0 : 1] = cell.world.num_checks() - before;
    EXPECT_FALSE(result.improved) << "stall " << stall;
    EXPECT_EQ(WhyPathInvalid(result.path, cell.fine), "") << "stall " << stall;
  }
  EXPECT_LT(checks[0] * 2, checks[1]);
}

// Candidates screened at a resolution that steps over a thin wall across the straight line:
// the shorter ones cross it between waypoints, and only one the fine resolution passes is
// returned.
TEST(StompTest, ACandidateThatOnlyPassesTheSearchResolutionIsNotReturned) {
  const kinematics::JointSpace space = kinematics::JointSpace::Symmetric(2, 2.0);
  std::vector<roadmap::testing::DiskWorld::Disk> wall;
  for (double y = -0.45; y <= 0.45; y += 0.01) wall.push_back({Eigen::Vector2d(0.13, y), 0.01});
  const roadmap::testing::DiskWorld world{wall};
  const collision::MotionChecker fine{space, world, 0.002};
  const collision::MotionChecker coarse{space, world, 0.5};
  const std::vector<Eigen::VectorXd> around = {Eigen::Vector2d(-1, 0), Eigen::Vector2d(0, 0.6),
                                               Eigen::Vector2d(1, 0)};
  ASSERT_EQ(WhyPathInvalid(around, fine), "");
  ASSERT_TRUE(coarse.IsFree(around.front(), around.back()));
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    StompOptions options;
    options.seed = seed;
    const StompResult result = SmoothPath(around, coarse, fine, options);
    EXPECT_EQ(WhyPathInvalid(result.path, fine), "") << "seed " << seed;
  }
}

}  // namespace
}  // namespace taskseq::refine
