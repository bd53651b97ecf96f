// Step 3: the GTSP over the clusters, on the current edge costs.
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "core/common/status_macros.h"
#include "core/gtsp/symmetric_instance.h"
#include "core/sequencing/gtsp_windows.h"
#include "core/sequencing/stages.h"

namespace taskseq::sequencing {

namespace {

// Cold trials of an eager solve's GTSP when no mode is asked for.
constexpr int kPipelineColdTrials = 4;

// The GTSP's edges, one per added pair in key order (a blocked one at +inf): refined costs
// where a leg has been refined, estimates elsewhere. `edges` is overwritten in place. When it
// already held every pair (a re-solve: only costs changed), no memory is taken again and the
// edges whose costs changed are returned; nullopt when the pairs are not those it held.
std::optional<std::vector<gtsp::GtspEdge>> FillEdgeList(const SolveState& state,
                                                        std::vector<gtsp::GtspEdge>& edges) {
  const auto pairs = static_cast<size_t>(state.edge_costs->stats().pairs);
  bool same_pairs = edges.size() == pairs;
  edges.resize(pairs);
  std::vector<gtsp::GtspEdge> changed;
  size_t i = 0;
  auto refined = state.refined.begin();  // both in key order
  state.edge_costs->ForEachPair([&](const roadmap::PairKey& key, double cost) {
    while (refined != state.refined.end() && refined->first < key) ++refined;
    const bool is_refined = refined != state.refined.end() && refined->first == key;
    const gtsp::GtspEdge now{key.first, key.second, is_refined ? refined->second.cost : cost};
    gtsp::GtspEdge& edge = edges[i++];
    if (same_pairs) {
      same_pairs = edge.from == now.from && edge.to == now.to;
      if (edge.cost != now.cost) changed.push_back(now);
    }
    edge = now;
  });
  if (!same_pairs) return std::nullopt;
  return changed;
}

// The time limit is an outer safety stop: when it ends a search, the result says so.
void MarkBudgetStop(SolveState& state, const gtsp::GtspTour& tour) {
  if (tour.stats.stop_reason == common::StopReason::kBudget && !state.stop.ShouldStop()) {
    state.result.stop_reason = common::StopReason::kBudget;
  }
}

// The GTSP search's progress as the stage's.
common::ProgressSink GtspProgress(const SolveState& state) {
  return [&state](const common::ProgressEvent& e) {
    state.Report("gtsp", e.done, e.total, e.best_cost);
  };
}

// The whole instance, solved on the solver kept from the solve before when the pairs are
// the same (its changed costs set in it: a lazy round on examples/ur5_table.json changes one
// or two of 484,804), else on one built anew, kept when it is dense.
absl::StatusOr<gtsp::GtspTour> SolveWhole(SolveState& state, const gtsp::GtspOptions& options) {
  const auto changed = FillEdgeList(state, state.gtsp_edges);
  if (state.gtsp_solver) {
    if (changed) {
      TASKSEQ_RETURN_IF_ERROR(state.gtsp_solver->SetSymmetricCosts(*changed));
    } else {
      state.gtsp_solver.reset();
      state.gtsp_solver_charge = {};  // given back before the next is charged
    }
  }
  if (!state.gtsp_solver) {
    TASKSEQ_ASSIGN_OR_RETURN(
        gtsp::ChargedInstance charged,
        gtsp::BuildSymmetricInstance(state.clusters, static_cast<int>(state.configs.qs.size()),
                                     state.gtsp_edges, state.memory, state.stop));
    if (charged.instance.storage() != gtsp::CostStorage::kDense) {
      return RunGtsp(state, charged.instance, options);
    }
    TASKSEQ_ASSIGN_OR_RETURN(gtsp::GtspSolver solver,
                             gtsp::GtspSolver::Create(std::move(charged.instance), state.stop));
    state.gtsp_solver.emplace(std::move(solver));
    state.gtsp_solver_charge = std::move(charged.charge);
  }
  TASKSEQ_ASSIGN_OR_RETURN(gtsp::GtspTour tour,
                           state.gtsp_solver->Solve(options, state.stop, GtspProgress(state)));
  MarkBudgetStop(state, tour);
  return tour;
}

}  // namespace

gtsp::GtspOptions GtspOptionsOf(const SolveState& state) {
  gtsp::GtspOptions o;
  o.mode = state.options.gtsp_mode.value_or(state.lazy ? gtsp::GtspMode::kFast
                                                       : gtsp::GtspMode::kDefault);
  o.seed = state.options.seed;
  o.time_limit_s = state.options.gtsp_time_limit_s;
  o.num_threads = state.options.num_threads;
  o.start_cluster = state.home_cluster;
  // Unless a mode is asked for, an eager solve keeps four cold trials at every size: its
  // GTSP time must not grow with the library default's sixteen above 100 clusters.
  if (!state.options.gtsp_mode && o.mode == gtsp::GtspMode::kDefault) {
    o.cold_trials = kPipelineColdTrials;
  }
  return o;
}

absl::StatusOr<gtsp::GtspTour> RunGtsp(SolveState& state, const gtsp::GtspInstance& instance,
                                       const gtsp::GtspOptions& options) {
  TASKSEQ_ASSIGN_OR_RETURN(gtsp::GtspTour tour,
                           gtsp::SolveGtsp(instance, options, state.stop, GtspProgress(state)));
  MarkBudgetStop(state, tour);
  return tour;
}

bool SolvesInWindows(const SolveState& state) {
  return WantsWindows(state.clusters, static_cast<int>(state.configs.qs.size()),
                      GtspWindowOptions{});
}

absl::StatusOr<gtsp::GtspTour> SolveGtsp(SolveState& state, const std::vector<int>& warm,
                                         bool resolve, const std::vector<int>& changed) {
  const int num_vertices = static_cast<int>(state.configs.qs.size());
  gtsp::GtspOptions o = GtspOptionsOf(state);
  GtspWindowOptions windows;
  if (resolve && !warm.empty()) {
    o.mode = gtsp::GtspMode::kFast;
    // Lazy re-solves repeat and change little: one trial from the warm tour, briefly.
    if (state.lazy) {
      o.max_iterations = 40L * static_cast<long>(state.clusters.size());
      o.cold_trials = 1;
      windows.iterations_per_cluster = 40;
      windows.max_sweeps = 1;
      windows.centres = changed;
    }
  }
  // Hundreds of clusters: their order on the large scale is the warm tour's, and windows
  // along it cost the same per cluster however long the tour is.
  if (warm.size() == state.clusters.size() && SolvesInWindows(state)) {
    o.max_iterations = 0;  // each window is bounded by windows.iterations_per_cluster
    const auto progress = [&state](const common::ProgressEvent& e) {
      state.Report("gtsp", e.done, e.total, e.best_cost, e.message);
    };
    FillEdgeList(state, state.gtsp_edges);
    if (!state.window_graph || state.window_graph->num_edges() != state.gtsp_edges.size()) {
      state.window_graph.reset();  // its charge given back first
      TASKSEQ_ASSIGN_OR_RETURN(
          state.window_graph,
          WindowGraph::Build(state.clusters, num_vertices, state.gtsp_edges, state.memory));
    }
    TASKSEQ_ASSIGN_OR_RETURN(gtsp::GtspTour tour,
                             SolveGtspInWindows(*state.window_graph, state.gtsp_edges, warm, o,
                                                windows, state.memory, state.stop, progress));
    MarkBudgetStop(state, tour);
    return tour;
  }
  o.warm_start = warm;
  if (!resolve && o.mode == gtsp::GtspMode::kFast) {
    o.cold_trials = std::max(o.cold_trials, state.first_solve_cold_trials);
  }
  return SolveWhole(state, o);
}

}  // namespace taskseq::sequencing
