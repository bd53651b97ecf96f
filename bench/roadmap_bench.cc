// Edge-cost estimation on the paper's planar scenario at +-2pi: all inter-task
// configuration pairs, estimated through our lazy RGG, against ground-truth geodesics
// (bench/planar_geodesics.h), and OMPL's LazyPRMstar beside it with the same validity
// checker, the same pairs and the same total time.
//   build/bench/roadmap_bench [--runs 5] [--nodes N] [--ompl-pairs 300] [--resolution R]
//                             [--shortcut]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/util/Console.h>
#include <CLI/CLI.hpp>

#include "bench/planar_geodesics.h"
#include "core/roadmap/edge_costs.h"

namespace {

using namespace taskseq;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(pos);
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

struct RunResult {
  double build_s = 0;
  double estimate_s = 0;
  std::vector<double> costs;
  long collision_checks = 0;
  roadmap::EdgeCostStats stats;
  int nodes = 0;
  int edges = 0;
  int edges_checked = 0;
};

}  // namespace

int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape): a benchmark may abort
  int runs = 5;
  int nodes = 0;
  int ompl_pairs = 300;
  double resolution_rad = collision::MotionChecker::kDefaultResolution;
  bool shortcut = false;
  CLI::App app{"roadmap_bench: edge costs against exact geodesics and OMPL's LazyPRMstar"};
  app.add_option("--runs", runs, "Runs a figure")->check(CLI::Range(1, 1000));
  app.add_option("--nodes", nodes, "Roadmap nodes (0: the default)")
      ->check(CLI::Range(0, 10000000));
  app.add_option("--ompl-pairs", ompl_pairs, "Pairs OMPL plans")->check(CLI::Range(1, 1000000));
  app.add_option("--resolution", resolution_rad, "Motion-check resolution [rad]")
      ->check(CLI::Range(1e-4, 0.1));
  app.add_flag("--shortcut", shortcut, "Shorten roadmap paths by straight skips");
  CLI11_PARSE(app, argc, argv);
  const double limit = 2 * std::numbers::pi;
  const bench::PlanarScenario s = bench::LoadPlanarScenario(limit);
  std::printf("planar scenario at +-2pi: %zu configurations, %zu inter-task pairs\n",
              s.configs.size(), s.cross_pairs.size());
  const int resolution = 1024;
  const auto truth = bench::PlanarGeodesics(
      s, limit, resolution, std::string(TASKSEQ_BINARY_DIR) + "/bench/planar_geodesics_1024.bin");
  int truth_paths = 0;
  for (double t : truth) truth_paths += std::isfinite(t);
  std::printf("ground truth: %d of %zu pairs joined (%d^2 grid, shortened)\n\n", truth_paths,
              truth.size(), resolution);

  auto world = collision::MakePlanarFclWorld(s.link_lengths, -limit, limit, s.boxes);
  const kinematics::JointSpace space = kinematics::JointSpace::Symmetric(2, limit);
  const collision::MotionChecker motion(space, **world, resolution_rad);

  roadmap::RoadmapOptions options;
  if (nodes > 0) options.sampling.target_count = nodes;
  std::vector<RunResult> results;
  for (int r = 0; r < runs; ++r) {
    RunResult result;
    const long checks0 = (*world)->num_checks();
    auto t0 = Clock::now();
    auto map = roadmap::Roadmap::Build(space, **world, options);
    result.build_s = Seconds(t0);
    t0 = Clock::now();
    roadmap::EdgeCostOptions cost_options;
    cost_options.shortcut = shortcut;
    auto costs = roadmap::EstimateEdgeCosts(*map, motion, s.configs, s.cross_pairs, cost_options);
    result.estimate_s = Seconds(t0);
    result.collision_checks = (*world)->num_checks() - checks0;
    for (const auto& e : costs->estimates) result.costs.push_back(e.cost);
    result.stats = costs->stats;
    result.nodes = map->num_nodes();
    result.edges = map->num_edges();
    result.edges_checked = map->num_edges() - map->CountEdges(roadmap::EdgeState::kUnknown);
    results.push_back(std::move(result));
  }
  std::vector<double> totals;
  for (const auto& r : results) totals.push_back(r.build_s + r.estimate_s);
  const RunResult& ours = results[0];  // same seed every run: same costs
  std::vector<double> ratios;
  int false_no_path = 0;
  int spurious = 0;
  for (size_t p = 0; p < truth.size(); ++p) {
    if (!std::isfinite(truth[p])) {
      spurious += std::isfinite(ours.costs[p]);
      continue;
    }
    if (!std::isfinite(ours.costs[p])) {
      ++false_no_path;
      continue;
    }
    ratios.push_back(ours.costs[p] / truth[p]);
  }
  std::printf(
      "ours: %d nodes, %d edges (%d checked lazily), %ld straight, %ld via roadmap, "
      "%ld collision checks\n",
      ours.nodes, ours.edges, ours.edges_checked, ours.stats.straight, ours.stats.via_roadmap,
      ours.collision_checks);
  std::printf("%-28s %10s %10s %10s %12s %10s\n", "method", "median", "p95", "no path*", "time s",
              "pairs");
  std::printf("%-28s %10.4f %10.4f %10d %12.3f %10zu\n", "taskseq lazy RGG", Quantile(ratios, 0.5),
              Quantile(ratios, 0.95), false_no_path, Quantile(totals, 0.5), truth.size());
  std::printf("   (time: median of %d runs; build %.3f s + estimate %.3f s in the first)\n", runs,
              ours.build_s, ours.estimate_s);
  if (spurious > 0)
    std::printf("   warning: %d pairs joined where the grid has no path\n", spurious);

  // OMPL LazyPRMstar: one multi-query roadmap over the same checker; each of a sample of
  // pairs gets our mean time per pair (at least 5 ms, since OMPL's per-query set-up alone
  // costs more than ours), and keeps its roadmap between queries.
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  auto state_space = std::make_shared<ompl::base::RealVectorStateSpace>(2);
  state_space->setBounds(-limit, limit);
  auto si = std::make_shared<ompl::base::SpaceInformation>(state_space);
  si->setStateValidityChecker([&](const ompl::base::State* st) {
    const auto* v = st->as<ompl::base::RealVectorStateSpace::StateType>();
    return (*world)->IsFree(Eigen::Vector2d(v->values[0], v->values[1]));
  });
  // Same motion resolution as ours: 0.01 rad over the 4pi * sqrt(2) extent.
  si->setStateValidityCheckingResolution(collision::MotionChecker::kDefaultResolution /
                                         state_space->getMaximumExtent());
  si->setup();
  ompl::geometric::LazyPRMstar planner(si);
  const double per_pair = std::max(0.005, Quantile(totals, 0.5) / truth.size());
  std::vector<double> ompl_ratios;
  int ompl_failed = 0;
  int sampled = 0;
  const auto t_ompl = Clock::now();
  const size_t stride = std::max<size_t>(1, truth.size() / ompl_pairs);
  std::vector<double> ours_sampled;
  for (size_t p = 0; p < truth.size() && sampled < ompl_pairs; p += stride) {
    if (!std::isfinite(truth[p])) continue;
    ++sampled;
    const auto& [a, b] = s.cross_pairs[p];
    auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
    ompl::base::ScopedState<> start(state_space);
    ompl::base::ScopedState<> goal(state_space);
    start[0] = s.configs[a][0];
    start[1] = s.configs[a][1];
    goal[0] = s.configs[b][0];
    goal[1] = s.configs[b][1];
    pdef->setStartAndGoalStates(start, goal);
    planner.clearQuery();
    planner.setProblemDefinition(pdef);
    const auto status = planner.solve(ompl::base::timedPlannerTerminationCondition(per_pair));
    if (status == ompl::base::PlannerStatus::EXACT_SOLUTION) {
      auto* path = pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
      ompl_ratios.push_back(path->length() / truth[p]);
    } else {
      ++ompl_failed;
    }
    if (std::isfinite(ours.costs[p])) ours_sampled.push_back(ours.costs[p] / truth[p]);
  }
  const double ompl_time = Seconds(t_ompl);
  const double ours_time_sampled = Quantile(totals, 0.5) * sampled / truth.size();
  std::printf("%-28s %10.4f %10.4f %10d %12.3f %10d\n", "OMPL LazyPRMstar",
              Quantile(ompl_ratios, 0.5), Quantile(ompl_ratios, 0.95), ompl_failed, ompl_time,
              sampled);
  std::printf("%-28s %10.4f %10.4f %10s %12.3f %10d\n", "taskseq on the same pairs",
              Quantile(ours_sampled, 0.5), Quantile(ours_sampled, 0.95), "-", ours_time_sampled,
              sampled);
  std::printf(
      "\nratios, OMPL / ours on the same pairs: median cost %.3f, time %.1f "
      "(OMPL had %.1f ms per pair)\n",
      Quantile(ompl_ratios, 0.5) / Quantile(ours_sampled, 0.5), ompl_time / ours_time_sampled,
      1000 * per_pair);
  std::printf("* no path: pairs the ground truth joins but the method did not (false 'no path')\n");
  return 0;
}
