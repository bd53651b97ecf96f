#include "core/refine/leg_refiner.h"

#include <gtest/gtest.h>

#include "core/refine/path_validation.h"
#include "tests/refine/disk_cell.h"
#include "tests/roadmap/fake_worlds.h"

namespace taskseq::refine {
namespace {

using roadmap::testing::DiskWorld;
using testing::DiskCell;

// A pin on the straight line from (-1, 0) to (1, 0), and a path round it: a coarse resolution
// steps over the pin, the fine one does not.
struct PinCell {
  kinematics::JointSpace space = kinematics::JointSpace::Symmetric(2, 2.0);
  DiskWorld world{{{Eigen::Vector2d(0.23, 0), 0.01}}};
  collision::MotionChecker fine{space, world, 0.002};
  std::vector<Eigen::VectorXd> around = {Eigen::Vector2d(-1, 0), Eigen::Vector2d(0, 0.2),
                                         Eigen::Vector2d(1, 0)};
};

// A detour around the disk, valid but long: up, across, down.
std::vector<Eigen::VectorXd> Detour() {
  return {Eigen::Vector2d(-1, 0), Eigen::Vector2d(-1, 1.5), Eigen::Vector2d(1, 1.5),
          Eigen::Vector2d(1, 0)};
}

TEST(LegRefinerTest, RefinedLegIsValidShorterAndRepeatable) {
  const DiskCell cell;
  const LegRefiner refiner(cell.fine, {});
  const auto leg = refiner.Refine(Detour(), 5, {});
  ASSERT_TRUE(leg.ok()) << leg.status();
  EXPECT_EQ(WhyPathInvalid(leg->path, cell.fine), "");
  EXPECT_LT(leg->cost, cell.space.PathLength(Detour()) - 0.5);
  EXPECT_GT(leg->cost, 2.0);  // The straight line crosses the disk.
  EXPECT_NEAR(leg->cost, cell.space.PathLength(leg->path), 1e-12);
  const auto again = refiner.Refine(Detour(), 5, {});
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->cost, leg->cost);
}

TEST(LegRefinerTest, ASegmentThatGrazesAnObstacleIsRepaired) {
  const DiskCell cell;
  const LegRefiner refiner(cell.fine, {});
  // The middle segment cuts the disk: the rough path was valid only at a coarse resolution.
  const std::vector<Eigen::VectorXd> grazing = {Eigen::Vector2d(-1, 0.45),
                                                Eigen::Vector2d(1, 0.45)};
  const auto leg = refiner.Refine(grazing, 1, {});
  ASSERT_TRUE(leg.ok()) << leg.status();
  EXPECT_EQ(WhyPathInvalid(leg->path, cell.fine), "");
}

TEST(LegRefinerTest, StopsAreErrorsAndTagsFollowTheOptions) {
  const DiskCell cell;
  const LegRefiner refiner(cell.fine, {});
  const common::Termination cancelled;
  cancelled.Cancel();
  EXPECT_EQ(refiner.Refine(Detour(), 1, cancelled).status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(refiner.Refine({}, 1, {}).status().code(), absl::StatusCode::kInternal);
  LegRefineOptions other;
  other.smooth = false;
  EXPECT_NE(LegRefiner(cell.fine, other).cache_tag(), refiner.cache_tag());
}

// The fresh plan searches at a coarse resolution that steps over a pin on the straight line;
// its candidate fails the fine resolution and is not taken, so the leg stays valid.
TEST(LegRefinerTest, AFreshPlanThatOnlyPassesTheCoarseResolutionIsNotUsed) {
  const PinCell cell;
  LegRefineOptions options;
  options.smooth = false;
  options.shortcut.random_attempts = 0;
  options.fresh_plan_resolution = 0.5;
  options.fresh_plan_min_excess = 0.0;  // `around` is 2 % longer than the straight line
  const auto leg = LegRefiner(cell.fine, options).Refine(cell.around, 3, {});
  ASSERT_TRUE(leg.ok()) << leg.status();
  EXPECT_EQ(WhyPathInvalid(leg->path, cell.fine), "");
  EXPECT_GT(leg->cost, 2.0 + 1e-3);  // not the straight line through the pin
  EXPECT_NE(LegRefiner(cell.fine, options).cache_tag(), LegRefiner(cell.fine, {}).cache_tag());
}

// A leg within fresh_plan_min_excess of its straight line gets no fresh plan (its checks are
// the rest of the refinement's); past it, one is searched.
TEST(LegRefinerTest, AFreshPlanIsTriedOnlyOnALegWellAboveItsStraightLine) {
  const PinCell cell;
  LegRefineOptions options;
  options.smooth = false;
  options.shortcut.random_attempts = 0;
  const auto checks_to_refine = [&](double min_excess) {
    options.fresh_plan_min_excess = min_excess;
    const long before = cell.world.num_checks();
    EXPECT_TRUE(LegRefiner(cell.fine, options).Refine(cell.around, 3, {}).ok());
    return cell.world.num_checks() - before;
  };
  const long gated = checks_to_refine(0.05);
  EXPECT_EQ(checks_to_refine(0.05), gated);
  EXPECT_GT(checks_to_refine(0.0), gated + 10);
  EXPECT_NE(LegRefiner(cell.fine, options).cache_tag(), LegRefiner(cell.fine, {}).cache_tag());
}

// Shortcuts are tried at the same coarse resolution, which steps over the pin: the straight
// cut fails the fine one, the leg is shortened again finely and stays valid.
TEST(LegRefinerTest, AShortcutThatOnlyPassesTheCoarseResolutionIsNotUsed) {
  const PinCell cell;
  LegRefineOptions options;
  options.smooth = false;
  options.fresh_plan_iterations = 0;
  options.fresh_plan_resolution = 0.5;
  const collision::MotionChecker coarse{cell.space, cell.world, 0.5};
  ASSERT_TRUE(coarse.IsFree(cell.around.front(), cell.around.back()));
  const auto leg = LegRefiner(cell.fine, options).Refine(cell.around, 3, {});
  ASSERT_TRUE(leg.ok()) << leg.status();
  EXPECT_EQ(WhyPathInvalid(leg->path, cell.fine), "");
  EXPECT_GT(leg->cost, 2.0 + 1e-5);  // round the pin, not through it
}

}  // namespace
}  // namespace taskseq::refine
