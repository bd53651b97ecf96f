#include "server/solve_progress.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace taskseq::server {
namespace {

constexpr double kNone = std::numeric_limits<double>::infinity();

struct Step {
  std::string stage;
  double done;
  double total;
  double best;
};

std::vector<v1::Progress> Convert(const std::vector<Step>& steps) {
  SolveProgress progress(1);
  std::vector<v1::Progress> out;
  for (const Step& s : steps) out.push_back(progress.Next({s.stage, s.done, s.total, s.best, ""}));
  return out;
}

// The stages as a planar solve reports them: GTSP again in a confirmation round.
TEST(SolveProgressTest, OverallOnlyGrowsAcrossStagesThatComeAgainAndDoneIsOne) {
  const auto events = Convert({{"ik", 0, 1, kNone},
                               {"ik", 1, 1, kNone},
                               {"correlation", 1, 1, kNone},
                               {"edge costs", 16, 132, kNone},
                               {"edge costs", 128, 132, kNone},
                               {"gtsp", 0, 1, 20.4},
                               {"gtsp", 0.4, 1, 18.6},
                               {"edge costs", 3, 10, 18.6},
                               {"gtsp", 0.9, 1, 18.5},
                               {"refine", 1, 21, kNone},
                               {"refine", 20, 21, kNone},
                               {"gtsp", 0, 1, 18.25},
                               {"confirm", 1, 6, 18.25},
                               {"done", 1, 1, 18.25}});
  for (size_t i = 1; i < events.size(); ++i) {
    EXPECT_GE(events[i].overall(), events[i - 1].overall()) << "event " << i;
  }
  EXPECT_EQ(events[7].overall(), events[6].overall());  // lazy checks after GTSP: held
  EXPECT_GT(events[8].overall(), events[7].overall());  // and GTSP past where it was
  EXPECT_GT(events[12].overall(), events[10].overall());
  EXPECT_LT(events[12].overall(), 1.0);
  EXPECT_EQ(events.back().overall(), 1.0);
  EXPECT_EQ(events[3].fraction(), 16.0 / 132.0);  // the stage's own fraction is kept
  EXPECT_EQ(events.back().revision(), 1);
}

// A job with joints that wrap: the window's stages in the first half, the torus's in the
// second.
TEST(SolveProgressTest, TwoPassesShareTheWholeAndTheSecondKeepsMoving) {
  SolveProgress progress(2);
  const auto next = [&](const std::string& stage, double done, int pass) {
    common::ProgressEvent e{stage, done, 1, kNone, ""};
    e.pass = pass;
    e.passes = 2;
    return progress.Next(e).overall();
  };
  const double window_ik = next("ik", 1, 1);
  const double window_gtsp = next("gtsp", 1, 1);
  const double torus_roadmap = next("roadmap", 0.5, 2);
  const double torus_ik = next("ik", 1, 2);
  const double torus_gtsp = next("gtsp", 0.5, 2);
  const double torus_refine = next("refine", 1, 2);
  EXPECT_LT(window_ik, window_gtsp);
  EXPECT_LE(window_gtsp, 0.5);
  EXPECT_GT(torus_roadmap, 0.5);
  EXPECT_LT(torus_roadmap, torus_ik);
  EXPECT_LT(torus_ik, torus_gtsp);
  EXPECT_LT(torus_gtsp, torus_refine);
  EXPECT_LT(torus_refine, 1.0);
  EXPECT_EQ(next("gtsp", 1, 1), torus_refine);  // the window's refine, late: held
}

TEST(SolveProgressTest, BestCostIsUnsetUntilThereIsATourThenKept) {
  const auto events = Convert({{"roadmap", 0, 1, kNone},
                               {"edge costs", 1, 2, kNone},
                               {"gtsp", 0, 1, 20.4},
                               {"refine", 1, 2, kNone},
                               {"confirm", 1, 1, 18.2}});
  EXPECT_FALSE(events[0].has_best_cost());
  EXPECT_FALSE(events[1].has_best_cost());
  ASSERT_TRUE(events[2].has_best_cost());
  EXPECT_EQ(events[2].best_cost(), 20.4);
  ASSERT_TRUE(events[3].has_best_cost());  // refine has no cost of its own: the tour's stands
  EXPECT_EQ(events[3].best_cost(), 20.4);
  EXPECT_EQ(events[4].best_cost(), 18.2);
}

TEST(SolveProgressTest, OddFractionsAndUnknownStagesStayInRange) {
  const auto events = Convert({{"edge costs", std::nan(""), 1, kNone},
                               {"edge costs", 5, 0, kNone},
                               {"edge costs", 7, 2, kNone},
                               {"some stage", 1, 1, kNone},
                               {"gtsp", -1, 1, kNone}});
  for (const v1::Progress& p : events) {
    EXPECT_GE(p.fraction(), 0.0);
    EXPECT_LE(p.fraction(), 1.0);
    EXPECT_GE(p.overall(), 0.0);
    EXPECT_LE(p.overall(), 1.0);
  }
  EXPECT_EQ(events[2].fraction(), 1.0);
  EXPECT_EQ(events[3].overall(), events[2].overall());  // an unknown stage moves nothing
}

}  // namespace
}  // namespace taskseq::server
