#include "core/sequencing/robotsp.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/sequencing/stages.h"

namespace taskseq::sequencing {

absl::Status RunRoboTsp(SolveState& state) {
  TASKSEQ_RETURN_IF_ERROR(ComputeConfigurations(state, /*torus_copies=*/false));
  if (state.configs.reachable.empty()) return absl::OkStatus();
  state.clock.Next("gtsp");
  TASKSEQ_ASSIGN_OR_RETURN(state.tour, TaskSpaceTour(state, /*use_warm_start=*/false));
  TASKSEQ_RETURN_IF_ERROR(BuildRoadmap(state));
  TASKSEQ_RETURN_IF_ERROR(MakeEdgeCosts(state, /*lazy=*/false));
  state.clock.Next("edge costs");
  const std::vector<roadmap::PairKey> legs = LegKeys(state.tour);
  TASKSEQ_RETURN_IF_ERROR(state.edge_costs->AddPairs(legs, state.stop, state.progress));
  double estimated = 0.0;
  for (const roadmap::PairKey& key : legs) {
    const roadmap::CostEstimate& estimate = state.edge_costs->estimate(key);
    if (!std::isfinite(estimate.cost)) {
      return absl::NotFoundError(absl::StrCat(
          "no collision-free tour: robotsp found no path between the configurations chosen "
          "for consecutive tasks (",
          estimate.reason, ")"));
    }
    estimated += estimate.cost;
  }
  state.result.stats.estimated_tour_cost = estimated;
  return RefineTour(state, state.tour);
}

}  // namespace taskseq::sequencing
