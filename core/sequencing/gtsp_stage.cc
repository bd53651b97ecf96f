// Step 3: the GTSP over the clusters, on the current edge costs.
#include <cmath>

#include "core/common/status_macros.h"
#include "core/gtsp/symmetric_instance.h"
#include "core/sequencing/gtsp_windows.h"
#include "core/sequencing/stages.h"

namespace taskseq::sequencing {

namespace {

// The GTSP's edges, one per added pair in key order (a blocked one at +inf): refined costs
// where a leg has been refined, estimates elsewhere. `edges` is overwritten in place: when it
// already holds every pair (a re-solve: only costs changed), no memory is taken again.
void FillEdgeList(const SolveState& state, std::vector<gtsp::GtspEdge>& edges) {
  edges.resize(static_cast<size_t>(state.edge_costs->stats().pairs));
  size_t i = 0;
  auto refined = state.refined.begin();  // both in key order
  state.edge_costs->ForEachPair([&](const roadmap::PairKey& key, double cost) {
    while (refined != state.refined.end() && refined->first < key) ++refined;
    const bool is_refined = refined != state.refined.end() && refined->first == key;
    edges[i++] = {key.first, key.second, is_refined ? refined->second.cost : cost};
  });
}

std::vector<gtsp::GtspEdge> EdgeList(const SolveState& state) {
  std::vector<gtsp::GtspEdge> edges;
  FillEdgeList(state, edges);
  return edges;
}

// The time limit is an outer safety stop: when it ends a search, the result says so.
void MarkBudgetStop(SolveState& state, const gtsp::GtspTour& tour) {
  if (tour.stats.stop_reason == common::StopReason::kBudget && !state.stop.ShouldStop()) {
    state.result.stop_reason = common::StopReason::kBudget;
  }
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
  return o;
}

absl::StatusOr<gtsp::GtspTour> RunGtsp(SolveState& state, const gtsp::GtspInstance& instance,
                                       const gtsp::GtspOptions& options) {
  const auto progress = [&state](const common::ProgressEvent& e) {
    state.Report("gtsp", e.done, e.total, e.best_cost);
  };
  TASKSEQ_ASSIGN_OR_RETURN(gtsp::GtspTour tour,
                           gtsp::SolveGtsp(instance, options, state.stop, progress));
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
    FillEdgeList(state, state.window_edges);
    if (!state.window_graph || state.window_graph->num_edges() != state.window_edges.size()) {
      state.window_graph.reset();  // its charge given back first
      TASKSEQ_ASSIGN_OR_RETURN(
          state.window_graph,
          WindowGraph::Build(state.clusters, num_vertices, state.window_edges, state.memory));
    }
    TASKSEQ_ASSIGN_OR_RETURN(gtsp::GtspTour tour,
                             SolveGtspInWindows(*state.window_graph, state.window_edges, warm, o,
                                                windows, state.memory, state.stop, progress));
    MarkBudgetStop(state, tour);
    return tour;
  }
  TASKSEQ_ASSIGN_OR_RETURN(
      const gtsp::ChargedInstance charged,
      gtsp::BuildSymmetricInstance(state.clusters, num_vertices, EdgeList(state), state.memory));
  o.warm_start = warm;
  return RunGtsp(state, charged.instance, o);
}

}  // namespace taskseq::sequencing
