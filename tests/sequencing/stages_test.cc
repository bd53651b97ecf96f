#include "core/sequencing/stages.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include <gtest/gtest.h>
#include "absl/strings/match.h"

#include "core/refine/path_validation.h"
#include "tests/sequencing/planar_fixture.h"

namespace taskseq::sequencing {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

SequencingOptions SmallOptions() {
  SequencingOptions o;
  o.roadmap.sampling.target_count = 300;
  o.num_threads = 1;
  return o;
}

// The planar scenario's first `n` tasks at +-2pi: small enough to reason about.
testing::PlanarFixture FirstTasks(size_t n, bool with_home) {
  testing::PlanarFixture f = testing::LoadPlanar(kTwoPi, with_home);
  f.problem.tasks.resize(n);
  return f;
}

TEST(StagesTest, ConfigurationsHoldTorusCopiesClustersAndUnreachableReasons) {
  const testing::PlanarFixture f = FirstTasks(6, /*with_home=*/true);
  const SequencingOptions options = SmallOptions();
  SolveState with_copies(f.problem, options, {}, {});
  ASSERT_TRUE(ComputeConfigurations(with_copies, /*torus_copies=*/true).ok());
  SolveState without(f.problem, options, {}, {});
  ASSERT_TRUE(ComputeConfigurations(without, /*torus_copies=*/false).ok());
  const Configurations& c = with_copies.configs;
  EXPECT_EQ(c.reachable.size() + with_copies.result.unreachable.size(), 6u);
  for (const UnreachableTask& u : with_copies.result.unreachable) EXPECT_FALSE(u.reason.empty());
  // Home is the last cluster and the last configuration.
  ASSERT_EQ(with_copies.clusters.size(), c.reachable.size() + 1);
  EXPECT_EQ(with_copies.home_cluster, static_cast<int>(c.reachable.size()));
  EXPECT_EQ(with_copies.clusters.back(), std::vector<int>{c.home});
  EXPECT_EQ(c.home, static_cast<int>(c.qs.size()) - 1);
  // At +-2pi each IK solution has up to 4 copies; RoboTSP keeps one per solution (<= 2).
  for (size_t k = 0; k < c.reachable.size(); ++k) {
    EXPECT_LE(without.clusters[k].size(), 2u);
    EXPECT_GT(with_copies.clusters[k].size(), without.clusters[k].size());
    for (int v : with_copies.clusters[k]) {
      EXPECT_EQ(c.task_of[v], c.reachable[k]);
      EXPECT_TRUE(f.cell->checker().IsFree(c.qs[v]));
    }
  }
  EXPECT_EQ(with_copies.result.stats.configurations, static_cast<int>(c.qs.size()) - 1);
}

TEST(StagesTest, AnEagerSolveKeepsFourGtspTrialsUnlessAModeIsAskedFor) {
  const testing::PlanarFixture f = FirstTasks(6, /*with_home=*/true);
  SequencingOptions options = SmallOptions();
  SolveState state(f.problem, options, {}, {});
  state.lazy = false;
  EXPECT_EQ(GtspOptionsOf(state).mode, gtsp::GtspMode::kDefault);
  EXPECT_EQ(GtspOptionsOf(state).cold_trials, 4);
  state.lazy = true;
  EXPECT_EQ(GtspOptionsOf(state).mode, gtsp::GtspMode::kFast);
  EXPECT_EQ(GtspOptionsOf(state).cold_trials, 0) << "the fast mode's own count";
  options.gtsp_mode = gtsp::GtspMode::kDefault;
  SolveState asked(f.problem, options, {}, {});
  asked.lazy = false;
  EXPECT_EQ(GtspOptionsOf(asked).cold_trials, 0) << "the library default's count";
}

TEST(StagesTest, TheTaskSpaceTourTakesOneConfigurationPerCluster) {
  const testing::PlanarFixture f = FirstTasks(10, /*with_home=*/false);
  const SequencingOptions options = SmallOptions();
  SolveState state(f.problem, options, {}, {});
  ASSERT_TRUE(ComputeConfigurations(state, true).ok());
  const auto order = TaskSpaceClusterOrder(state, false);
  ASSERT_TRUE(order.ok()) << order.status();
  const std::vector<int> tour = *BestConfigurationsForOrder(state, *order, {});
  ASSERT_EQ(tour.size(), state.clusters.size());
  std::set<int> tasks;
  for (int v : tour) tasks.insert(state.configs.task_of[v]);
  EXPECT_EQ(tasks.size(), state.clusters.size());
  // RoboTSP's re-choice: a blocked pair is never chosen again for the same order.
  const std::set<roadmap::PairKey> blocked = {LegKeys(tour).front()};
  const std::vector<int> rechosen = *BestConfigurationsForOrder(state, *order, blocked);
  ASSERT_EQ(rechosen.size(), tour.size());
  for (const roadmap::PairKey& key : LegKeys(rechosen)) EXPECT_FALSE(blocked.count(key));
}

TEST(StagesTest, TheSeedsConsecutiveTasksAreCorrelatedSoItsTourIsAGtspTour) {
  const testing::PlanarFixture f = FirstTasks(10, /*with_home=*/false);
  SequencingOptions options = SmallOptions();
  options.correlation.k = 1;  // too few neighbours to hold a tour
  SolveState state(f.problem, options, {}, {});
  ASSERT_TRUE(ComputeConfigurations(state, true).ok());
  ASSERT_TRUE(BuildRoadmap(state).ok());
  ASSERT_TRUE(MakeEdgeCosts(state, /*lazy=*/true).ok());
  ASSERT_TRUE(CorrelatePairs(state, options.correlation).ok());
  const long correlated = state.edge_costs->stats().pairs;
  const double used = state.memory.used_bytes();
  const auto order = TaskSpaceClusterOrder(state, false);
  ASSERT_TRUE(order.ok()) << order.status();
  ASSERT_TRUE(CorrelateConsecutive(state, *order).ok());
  const long added = state.edge_costs->stats().pairs - correlated;
  EXPECT_GT(added, 0);
  // Only the pairs not correlated yet are charged, and again none.
  const double per_pair = (state.memory.used_bytes() - used) / static_cast<double>(added);
  EXPECT_GT(per_pair, 0.0);
  EXPECT_LE(per_pair, 4.0 * state.edge_costs->BytesPerPair());
  const double after = state.memory.used_bytes();
  ASSERT_TRUE(CorrelateConsecutive(state, *order).ok());
  EXPECT_EQ(state.memory.used_bytes(), after);
  // Every configuration pair of consecutive clusters is an edge, whichever is chosen.
  for (size_t k = 0; k < order->size(); ++k) {
    for (int a : state.clusters[(*order)[k]]) {
      for (int b : state.clusters[(*order)[(k + 1) % order->size()]]) {
        EXPECT_TRUE(std::isfinite(state.edge_costs->cost(roadmap::MakePairKey(a, b))));
      }
    }
  }
  const auto tour = SolveGtsp(state, *BestConfigurationsForOrder(state, *order, {}), false);
  ASSERT_TRUE(tour.ok()) << tour.status();
  EXPECT_EQ(tour->vertices.size(), state.clusters.size());
}

// Steps 1-3 on lazy costs: `state` holds the GTSP's first tour, its legs unchecked.
void SolveOnLazyCosts(SolveState& state) {
  ASSERT_TRUE(ComputeConfigurations(state, true).ok());
  ASSERT_TRUE(BuildRoadmap(state).ok());
  ASSERT_TRUE(MakeEdgeCosts(state, /*lazy=*/true).ok());
  ASSERT_TRUE(CorrelatePairs(state, state.options.correlation).ok());
  const auto gtsp = SolveGtsp(state, {}, false);
  ASSERT_TRUE(gtsp.ok()) << gtsp.status();
  state.tour = gtsp->vertices;
}

TEST(StagesTest, LazyConfirmationLeavesATourOfCheckedLegsThatRefinementKeepsValid) {
  const testing::PlanarFixture f = FirstTasks(10, /*with_home=*/true);
  const SequencingOptions options = SmallOptions();
  SolveState state(f.problem, options, {}, {});
  SolveOnLazyCosts(state);
  if (HasFatalFailure()) return;
  // The GTSP solves on bounds; it checks nothing itself.
  EXPECT_EQ(state.edge_costs->num_unchecked(), state.result.stats.configuration_pairs);
  ASSERT_TRUE(ConfirmCheckedTour(state).ok());
  for (const roadmap::PairKey& key : LegKeys(state.tour)) {
    EXPECT_TRUE(state.edge_costs->IsChecked(key));
  }
  ASSERT_TRUE(RefineTour(state, state.tour).ok());
  EXPECT_TRUE(state.tour_refined);
  const double refined = RefinedCost(state, state.tour);
  // An expired deadline now stops the next stage, with a refined tour in hand.
  SolveState late(f.problem, options, common::Termination::After(0.0), {});
  EXPECT_EQ(ComputeConfigurations(late, true).code(), absl::StatusCode::kDeadlineExceeded);
  const SequencingResult result = TakeResult(state);
  EXPECT_NEAR(result.cost, refined, 1e-6);
  EXPECT_EQ(result.stops.front().task_id, "home");
  for (const Leg& leg : result.legs) {
    EXPECT_EQ(refine::WhyPathInvalid(leg.path, state.fine), "");
  }
}

TEST(StagesTest, LazyRoundsThatRunOutKeepTheCheapestCheckedTourAtItsCheckedCost) {
  // At +-pi the planar tour's legs keep rising for several rounds: a bound on them ends the
  // loop early, with a tour of checked legs whose recorded cost is the checked one.
  const testing::PlanarFixture f = testing::LoadPlanar(std::numbers::pi, /*with_home=*/true);
  double first_checked = std::numeric_limits<double>::infinity();
  for (int rounds = 0; rounds <= 4; ++rounds) {
    SequencingOptions options = SmallOptions();
    options.lazy_rounds = rounds;
    SolveState state(f.problem, options, {}, {});
    SolveOnLazyCosts(state);
    if (HasFatalFailure()) return;
    ASSERT_TRUE(ConfirmCheckedTour(state).ok()) << "lazy_rounds " << rounds;
    double checked = 0.0;
    for (const roadmap::PairKey& key : LegKeys(state.tour)) {
      ASSERT_TRUE(state.edge_costs->IsChecked(key));
      checked += state.edge_costs->cost(key);
    }
    EXPECT_NEAR(state.result.stats.estimated_tour_cost, checked, 1e-9) << "lazy_rounds " << rounds;
    if (rounds == 0) first_checked = checked;
    EXPECT_LE(checked, first_checked + 1e-9) << "lazy_rounds " << rounds;
  }
}

TEST(StagesTest, LazyRoundsEndOnceTheyStopFindingCheaperPassableTours) {
  // With patience p the rounds end at most p re-solves after the one that found the cheapest
  // passable tour, so more patience never means fewer rounds, and a tour it keeps costs no
  // more than one kept sooner.
  const testing::PlanarFixture f = testing::LoadPlanar(std::numbers::pi, /*with_home=*/true);
  std::vector<int> rounds_run;
  std::vector<double> kept_costs;
  for (const int patience : {0, 1, 2, 40}) {
    SequencingOptions options = SmallOptions();
    options.lazy_patience = patience;
    int resolves = 0;
    const common::ProgressSink count = [&resolves](const common::ProgressEvent& e) {
      if (e.stage == "gtsp" && absl::EndsWith(e.message, "legs checked")) ++resolves;
    };
    SolveState state(f.problem, options, {}, count);
    SolveOnLazyCosts(state);
    if (HasFatalFailure()) return;
    ASSERT_TRUE(ConfirmCheckedTour(state).ok()) << "lazy_patience " << patience;
    for (const roadmap::PairKey& key : LegKeys(state.tour)) {
      ASSERT_TRUE(state.edge_costs->IsChecked(key));
    }
    rounds_run.push_back(resolves);
    kept_costs.push_back(state.result.stats.estimated_tour_cost);
  }
  for (size_t i = 1; i < rounds_run.size(); ++i) {
    EXPECT_LE(rounds_run[i - 1], rounds_run[i]) << "patience index " << i;
    EXPECT_LE(kept_costs[i], kept_costs[i - 1] + 1e-9) << "patience index " << i;
  }
  EXPECT_LT(rounds_run.front(), rounds_run.back()) << "the planar rounds keep finding tours";
}

TEST(StagesTest, LegsRaisedInOneSolveAreCheckedFirstInAnotherWhereTheirMotionsAreTheSame) {
  // At +-pi the planar tour's legs rise: a second solve of the cell told of them checks them
  // before its first GTSP solve, to the same estimates (the same roadmap), and nothing else.
  const testing::PlanarFixture f = testing::LoadPlanar(std::numbers::pi, /*with_home=*/true);
  const SequencingOptions options = SmallOptions();
  SolveState first(f.problem, options, {}, {});
  SolveOnLazyCosts(first);
  if (HasFatalFailure()) return;
  ASSERT_TRUE(ConfirmCheckedTour(first).ok());
  const std::vector<ConfigurationLeg> raised = RaisedLegsSharedWith(first, first.space);
  ASSERT_FALSE(raised.empty());
  for (const ConfigurationLeg& leg : raised) {
    EXPECT_GT(first.space.Distance(leg.q_from, leg.q_to), 0.0);
  }
  // On the torus a leg that wraps is another motion: it is left out.
  std::vector<kinematics::JointLimit> joints = first.space.joints();
  for (kinematics::JointLimit& j : joints) j.type = kinematics::JointType::kContinuous;
  const auto torus = kinematics::JointSpace::Create(joints);
  ASSERT_TRUE(torus.ok());
  const std::vector<ConfigurationLeg> shared = RaisedLegsSharedWith(first, *torus);
  EXPECT_LE(shared.size(), raised.size());
  for (const ConfigurationLeg& leg : shared) {
    EXPECT_NEAR(torus->Distance(leg.q_from, leg.q_to), first.space.Distance(leg.q_from, leg.q_to),
                1e-9);
  }

  SolveState second(f.problem, options, {}, {});
  second.raised_elsewhere = raised;
  // A leg whose ends are not this solve's configurations is passed over, however near.
  const auto [a, b] = LegKeys(first.tour).front();
  ConfigurationLeg elsewhere{first.configs.task_of[a], first.configs.task_of[b],
                             first.configs.qs[a], first.configs.qs[b]};
  elsewhere.q_to = elsewhere.q_to.array() + 1e-6;
  second.raised_elsewhere.push_back(elsewhere);
  ASSERT_TRUE(ComputeConfigurations(second, true).ok());
  ASSERT_TRUE(BuildRoadmap(second).ok());
  ASSERT_TRUE(MakeEdgeCosts(second, /*lazy=*/true).ok());
  ASSERT_TRUE(CorrelatePairs(second, options.correlation).ok());
  ASSERT_TRUE(CheckRaisedLegs(second).ok());
  long raised_checked = 0;
  first.edge_costs->ForEachPair([&](const roadmap::PairKey& key, double cost) {
    const Eigen::VectorXd& q_a = first.configs.qs[key.first];
    const Eigen::VectorXd& q_b = first.configs.qs[key.second];
    const bool is_raised = first.edge_costs->IsChecked(key) &&
                           (!std::isfinite(cost) || cost > first.space.Distance(q_a, q_b) + 1e-9);
    // The configurations of both solves are the same, in the same order.
    EXPECT_EQ(second.edge_costs->IsChecked(key), is_raised) << key.first << "-" << key.second;
    if (!is_raised) return;
    ++raised_checked;
    EXPECT_EQ(second.edge_costs->cost(key), cost);
  });
  EXPECT_EQ(raised_checked, static_cast<long>(raised.size()));
  EXPECT_EQ(second.edge_costs->num_unchecked(),
            second.result.stats.configuration_pairs - raised_checked);
}

}  // namespace
}  // namespace taskseq::sequencing
