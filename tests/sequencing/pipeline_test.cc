#include "core/sequencing/pipeline.h"

#include <algorithm>
#include <iterator>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/refine/path_validation.h"
#include "tests/sequencing/planar_fixture.h"

namespace taskseq::sequencing {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

SequencingOptions FastOptions() {
  SequencingOptions options;
  options.correlation = {8, 2.0, 0.0};
  options.gtsp_mode = gtsp::GtspMode::kFast;
  return options;
}

// For tests of behaviour rather than tour quality: a coarser motion check, a sixth of the
// collision checks (the planar tour is the same at 0.05 rad).
SequencingOptions CoarseOptions() {
  SequencingOptions options = FastOptions();
  options.resolution = 0.05;
  return options;
}

// Limits wider than 2pi with lazy costs: the tour of a 2pi window, then the torus's, lifted;
// valid inside the wide limits, and no dearer than the job cut to +-pi.
TEST(PipelineTest, AtPlusMinusTwoPiTheLiftedTorusTourIsValidAndNoDearerThanAtPlusMinusPi) {
  SequencingOptions options = CoarseOptions();
  options.edge_cost_mode = EdgeCostMode::kLazy;
  auto narrow = testing::LoadPlanar(std::numbers::pi, true);
  auto wide = testing::LoadPlanar(kTwoPi, true);
  const auto at_pi = Solve(narrow.problem, options);
  std::vector<common::ProgressEvent> events;
  const auto at_two_pi = Solve(wide.problem, options, common::Termination(),
                               [&events](const common::ProgressEvent& e) { events.push_back(e); });
  ASSERT_TRUE(at_pi.ok()) << at_pi.status();
  ASSERT_TRUE(at_two_pi.ok()) << at_two_pi.status();
  EXPECT_EQ(at_two_pi->stops.size(), at_pi->stops.size());
  EXPECT_LE(at_two_pi->cost, at_pi->cost * (1 + 1e-9));
  const collision::MotionChecker fine(wide.cell->joint_space(), wide.cell->checker(), 0.002);
  for (const Leg& leg : at_two_pi->legs) EXPECT_EQ(refine::WhyPathInvalid(leg.path, fine), "");
  EXPECT_EQ(at_two_pi->stops.front().q, *wide.problem.q_home);
  const auto lift = std::find_if(at_two_pi->timings.begin(), at_two_pi->timings.end(),
                                 [](const StageTiming& t) { return t.stage == "lift"; });
  EXPECT_NE(lift, at_two_pi->timings.end());  // the torus was solved, and lifted

  // Progress says so: the window's stages are pass 1 of 2, the torus's pass 2, and the
  // solve reports done once, last.
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().stage, "done");
  EXPECT_EQ(std::count_if(events.begin(), events.end(),
                          [](const common::ProgressEvent& e) { return e.stage == "done"; }),
            1);
  const auto torus_begins = std::find_if(
      events.begin(), events.end(), [](const common::ProgressEvent& e) { return e.pass == 2; });
  ASSERT_NE(torus_begins, events.end());
  EXPECT_NE(torus_begins, events.begin());
  for (auto e = events.begin(); e != std::prev(events.end()); ++e) {
    EXPECT_EQ(e->passes, 2) << e->stage;
    if (e < torus_begins) {
      EXPECT_EQ(e->pass, 1) << e->stage;
    }
  }
  EXPECT_TRUE(std::any_of(torus_begins, events.end(),
                          [](const common::ProgressEvent& e) { return e.stage == "ik"; }));
}

TEST(PipelineTest, PlanarTourIsValidReachesItsTasksAndCostsItsPaths) {
  auto f = testing::LoadPlanar(kTwoPi, false);
  const auto result = Solve(f.problem, FastOptions());
  ASSERT_TRUE(result.ok()) << result.status();
  std::vector<std::string> unreachable;
  for (const auto& u : result->unreachable) unreachable.push_back(u.task_id);
  std::sort(unreachable.begin(), unreachable.end());
  auto expected = f.expected_unreachable;
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(unreachable, expected);
  ASSERT_EQ(result->stops.size(), 21u);
  ASSERT_EQ(result->legs.size(), 21u);
  const collision::MotionChecker fine(f.cell->joint_space(), f.cell->checker(), 0.002);
  double total = 0.0;
  for (size_t i = 0; i < result->legs.size(); ++i) {
    const Leg& leg = result->legs[i];
    EXPECT_EQ(refine::WhyPathInvalid(leg.path, fine), "") << "leg " << i;
    EXPECT_TRUE(leg.path.front().isApprox(result->stops[leg.from].q));
    EXPECT_TRUE(leg.path.back().isApprox(result->stops[leg.to].q));
    EXPECT_NEAR(leg.cost, f.cell->joint_space().PathLength(leg.path), 1e-9);
    total += leg.cost;
  }
  EXPECT_NEAR(result->cost, total, 1e-9);
  for (const TourStop& stop : result->stops) {
    const auto& task = f.problem.tasks[stop.task_index];
    const Eigen::Vector3d reached = f.cell->CalcToolPose(stop.q).translation();
    EXPECT_LT((reached - task.X_WK.translation()).norm(), 1e-6) << stop.task_id;
  }
  // Far better than RoboTSP's 31.8 and near the optimum 18.13 (scenarios/README.md).
  EXPECT_LT(result->cost, 19.5);
}

TEST(PipelineTest, SameSeedSameTour) {
  auto f = testing::LoadPlanar(kTwoPi, true);
  SequencingOptions options = CoarseOptions();
  options.num_threads = 1;
  const auto a = Solve(f.problem, options);
  options.num_threads = 2;
  const auto b = Solve(f.problem, options);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->stops.size(), b->stops.size());
  for (size_t i = 0; i < a->stops.size(); ++i) {
    EXPECT_EQ(a->stops[i].task_id, b->stops[i].task_id);
    EXPECT_EQ(a->stops[i].q, b->stops[i].q);
  }
  EXPECT_EQ(a->cost, b->cost);
  EXPECT_EQ(a->stops.front().task_id, "home");
}

// With one nearest neighbour the tasks are correlated in pieces, which admit no tour: the
// relation is widened before any GTSP search, and the solve goes on to a tour.
TEST(PipelineTest, TasksCorrelatedInPiecesAreWidenedBeforeTheGtsp) {
  auto f = testing::LoadPlanar(std::numbers::pi, true);
  SequencingOptions options = CoarseOptions();
  options.correlation = {1, 0.0, 0.0};
  std::vector<std::string> stages;
  const auto result =
      Solve(f.problem, options, common::Termination(),
            [&stages](const common::ProgressEvent& e) { stages.push_back(e.stage); });
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->stops.size(), 22u);  // home and the 21 reachable tasks
  const auto first_gtsp = std::find(stages.begin(), stages.end(), "gtsp");
  const auto last_correlation = std::find(stages.rbegin(), stages.rend(), "correlation");
  ASSERT_NE(first_gtsp, stages.end());
  ASSERT_NE(last_correlation, stages.rend());
  EXPECT_GT(std::count(stages.begin(), stages.end(), "correlation"), 1);
  // base() is one past the element a reverse iterator points at.
  EXPECT_LT(std::prev(last_correlation.base()) - stages.begin(), first_gtsp - stages.begin());
}

TEST(PipelineTest, RoboTspBaselineKeepsAllTwentyOneTasksAtPlusMinusPi) {
  auto f = testing::LoadPlanar(std::numbers::pi, false);
  SequencingOptions options = FastOptions();
  options.method = Method::kRoboTsp;
  const auto result = Solve(f.problem, options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->stops.size(), 21u);
  EXPECT_EQ(result->unreachable.size(), 9u);
}

TEST(PipelineTest, BadInputIsAnErrorNamingTheField) {
  auto f = testing::LoadPlanar(kTwoPi, false);
  Problem dup = f.problem;
  dup.tasks[3].id = dup.tasks[0].id;
  auto r = Solve(dup, FastOptions());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("tasks[3].id: duplicate"), std::string::npos);
  Problem home = f.problem;
  home.q_home = Eigen::Vector2d(7.0, 0.0);
  r = Solve(home, FastOptions());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("home: q[0] = 7"), std::string::npos);
  Problem none = f.problem;
  none.tasks.clear();
  r = Solve(none, FastOptions());
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->stops.empty());
}

TEST(PipelineTest, CancellationStopsTheSolve) {
  auto f = testing::LoadPlanar(kTwoPi, false);
  const common::Termination stop;
  stop.Cancel();
  const auto r = Solve(f.problem, FastOptions(), stop);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kCancelled);
}

TEST(PipelineTest, MemoryLimitAtThePeakEstimateSolvesBelowItRefuses) {
  auto f = testing::LoadPlanar(kTwoPi, false);
  const auto unlimited = Solve(f.problem, CoarseOptions());
  ASSERT_TRUE(unlimited.ok()) << unlimited.status();
  const double peak = unlimited->stats.estimated_peak_memory_bytes;
  // Its own roadmap (3,000 nodes) alone is several MiB.
  EXPECT_GT(peak, 1e6);
  SequencingOptions options = CoarseOptions();
  options.memory_limit_bytes = peak;
  const auto at_peak = Solve(f.problem, options);
  ASSERT_TRUE(at_peak.ok()) << at_peak.status();
  EXPECT_EQ(at_peak->cost, unlimited->cost);
  options.memory_limit_bytes = peak * 0.9;
  const auto below = Solve(f.problem, options);
  ASSERT_FALSE(below.ok());
  EXPECT_EQ(below.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(below.status().message().rfind("memory: ", 0), 0u) << below.status();
}

// The benchmark's 30 tasks, each `copies` times, a micrometre apart.
Problem Replicated(const Problem& problem, int copies) {
  Problem big = problem;
  big.tasks.clear();
  for (int copy = 0; copy < copies; ++copy) {
    for (const Task& t : problem.tasks) {
      Task moved = t;
      moved.id = t.id + "/" + std::to_string(copy);
      moved.X_WK = geometry::Pose(t.X_WK.translation() + Eigen::Vector3d(1e-6 * copy, 0, 0),
                                  t.X_WK.rotation());
      big.tasks.push_back(moved);
    }
  }
  return big;
}

TEST(PipelineTest, AJobTooBigForItsMemoryIsRefusedNamingWhat) {
  auto f = testing::LoadPlanar(kTwoPi, false);
  SequencingOptions options = FastOptions();
  // 30,000 tasks (21,000 reachable): their task-space tour is sparse (a few MiB), and what
  // does not fit is their configuration pairs, 8 neighbours a task and 64 pairs a neighbour.
  const Problem big = Replicated(f.problem, 1000);
  options.correlation = {8, 0.0, 0.0};
  options.memory_limit_bytes = 256.0 * (1 << 20);
  auto r = Solve(big, options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(r.status().message().rfind("memory: configuration pairs (", 0), 0u) << r.status();
  options.memory_limit_bytes = 1.0;
  r = Solve(big, options);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("memory: configurations (IK solutions"), std::string::npos)
      << r.status();
  // A correlation radius (2 m) that makes every pair of them neighbours: 220 million pairs,
  // refused while they are listed, before they could fill memory.
  options.correlation = {8, 2.0, 0.0};
  options.memory_limit_bytes = 512.0 * (1 << 20);
  r = Solve(big, options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message().rfind("memory: correlated task pairs (more than ", 0), 0u)
      << r.status();
}

}  // namespace
}  // namespace taskseq::sequencing
