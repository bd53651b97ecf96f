// The result of a solve: the refined tour from home, its dense legs, the stats.
#include <algorithm>

#include "core/refine/path_validation.h"
#include "core/sequencing/stages.h"

namespace taskseq::sequencing {

SequencingResult TakeResult(SolveState& state) {
  SequencingResult& result = state.result;
  std::vector<int>& tour = state.tour;
  if (!tour.empty()) state.clock.Next("output");
  if (state.configs.home >= 0) {
    std::rotate(tour.begin(), std::find(tour.begin(), tour.end(), state.configs.home), tour.end());
  }
  for (int v : tour) {
    const int t = state.configs.task_of[v];
    result.stops.push_back({t < 0 ? "home" : state.problem.tasks[t].id, t, state.configs.qs[v]});
  }
  const std::vector<roadmap::PairKey> keys = LegKeys(tour);
  for (size_t i = 0; i < keys.size(); ++i) {
    Leg leg;
    leg.from = static_cast<int>(i);
    leg.to = static_cast<int>((i + 1) % tour.size());
    leg.path =
        refine::Densify(state.refined.at(keys[i]).path, state.space, state.options.output_step);
    if (tour[i] != keys[i].first) std::reverse(leg.path.begin(), leg.path.end());
    leg.cost = state.space.PathLength(leg.path);
    leg.estimated_cost = state.edge_costs->cost(keys[i]);
    result.cost += leg.cost;
    result.legs.push_back(std::move(leg));
  }
  state.clock.Next("");
  result.stats.collision_checks =
      state.problem.cell->checker().num_checks() - state.checks_at_start;
  result.stats.estimated_peak_memory_bytes = state.memory.peak_bytes();
  if (state.edge_costs != nullptr) {
    result.stats.configuration_pairs = state.edge_costs->stats().pairs;
  }
  return std::move(result);
}

}  // namespace taskseq::sequencing
