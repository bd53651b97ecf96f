#include "core/sequencing/robotsp.h"

#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/sequencing/stages.h"

namespace taskseq::sequencing {

namespace {

// Re-choices of configurations after blocked legs, before the baseline gives up.
constexpr int kMaxRechoices = 100;

}  // namespace

absl::Status ChooseRoboTspTour(SolveState& state) {
  TASKSEQ_RETURN_IF_ERROR(ComputeConfigurations(state, /*torus_copies=*/false));
  if (state.configs.reachable.empty()) return absl::OkStatus();
  state.clock.Next("gtsp");
  TASKSEQ_ASSIGN_OR_RETURN(const std::vector<int> order,
                           TaskSpaceClusterOrder(state, /*use_warm_start=*/false));
  TASKSEQ_RETURN_IF_ERROR(BuildRoadmap(state));
  TASKSEQ_RETURN_IF_ERROR(MakeEdgeCosts(state, /*lazy=*/false));
  // As a real implementation would: a pair of consecutive configurations with no path is
  // never chosen again, and the configurations are chosen anew for the same order.
  std::set<roadmap::PairKey> blocked;
  for (int round = 0;; ++round) {
    TASKSEQ_ASSIGN_OR_RETURN(state.tour, BestConfigurationsForOrder(state, order, blocked));
    if (state.tour.empty() || round == kMaxRechoices) {
      return absl::NotFoundError(absl::StrCat(
          "no collision-free tour: robotsp found no configurations for its task order whose "
          "consecutive pairs are joined by a free path (",
          blocked.size(), " pairs blocked)"));
    }
    state.clock.Next("edge costs");
    const std::vector<roadmap::PairKey> legs = LegKeys(state.tour);
    TASKSEQ_RETURN_IF_ERROR(state.edge_costs->AddPairs(legs, state.stop, state.progress));
    const size_t before = blocked.size();
    double estimated = 0.0;
    for (const roadmap::PairKey& key : legs) {
      const double cost = state.edge_costs->cost(key);
      if (!std::isfinite(cost)) blocked.insert(key);
      estimated += cost;
    }
    state.result.stats.estimated_tour_cost = estimated;
    if (blocked.size() == before) return absl::OkStatus();
  }
}

}  // namespace taskseq::sequencing
