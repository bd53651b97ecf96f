// Step 4 and the confirmations around it: lazy legs checked until the tour uses checked legs
// only, legs refined, and the GTSP re-solved with refined costs while that pays.
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/common/parallel_for.h"
#include "core/common/random.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"
#include "core/sequencing/stages.h"

namespace taskseq::sequencing {

namespace {

// The least relative gain of a lazy round's passable tour that keeps the rounds going.
constexpr double kLazyGain = 1e-3;

// The clusters at both ends of the legs for which `pick(leg index)` holds.
template <typename Pick>
std::vector<int> ClustersAtEnds(const SolveState& state, const std::vector<roadmap::PairKey>& legs,
                                Pick pick) {
  std::vector<int> cluster_of(state.configs.qs.size(), -1);
  for (size_t c = 0; c < state.clusters.size(); ++c) {
    for (int v : state.clusters[c]) cluster_of[v] = static_cast<int>(c);
  }
  std::vector<int> ends;
  for (size_t i = 0; i < legs.size(); ++i) {
    if (!pick(i)) continue;
    ends.push_back(cluster_of[legs[i].first]);
    ends.push_back(cluster_of[legs[i].second]);
  }
  return ends;
}

// The legs' current costs.
std::vector<double> LegCosts(const SolveState& state, const std::vector<roadmap::PairKey>& legs) {
  std::vector<double> costs;
  costs.reserve(legs.size());
  for (const roadmap::PairKey& key : legs) costs.push_back(state.edge_costs->cost(key));
  return costs;
}

// The clusters at both ends of the legs that are blocked or whose costs rose above
// `bounds` (theirs before checking): where a re-solve has something to mend.
std::vector<int> ClustersOfRaisedLegs(const SolveState& state,
                                      const std::vector<roadmap::PairKey>& legs,
                                      const std::vector<double>& bounds) {
  return ClustersAtEnds(state, legs, [&](size_t i) {
    const double cost = state.edge_costs->cost(legs[i]);
    return RoseAbove(cost, bounds[i]);
  });
}

// Checks the tour's unchecked legs; true when all of its legs are passable.
absl::StatusOr<bool> CheckLegs(SolveState& state, const std::vector<int>& tour) {
  state.clock.Next("edge costs");
  return state.edge_costs->CheckLegs(LegKeys(tour), state.stop, state.progress);
}

// The refined leg for `key`, from the leg cache when it has it.
absl::StatusOr<refine::RefinedLeg> RefineLeg(const SolveState& state, const roadmap::PairKey& key) {
  const roadmap::CostEstimate& estimate = state.edge_costs->estimate(key);
  const uint64_t seed = common::DeriveSeed(
      state.options.seed, static_cast<uint64_t>(key.first) * 1000003u + key.second);
  const Eigen::VectorXd& q_a = state.configs.qs[key.first];
  const Eigen::VectorXd& q_b = state.configs.qs[key.second];
  LegCache* cache = state.problem.leg_cache;
  const std::string tag = absl::StrCat(state.refiner.cache_tag(), "/", state.edge_costs->tag(), "/",
                                       seed, "/", estimate.cost);
  if (cache != nullptr) {
    if (std::optional<refine::RefinedLeg> known = cache->FindRefined(q_a, q_b, tag)) return *known;
  }
  TASKSEQ_ASSIGN_OR_RETURN(refine::RefinedLeg leg,
                           state.refiner.Refine(estimate.path, seed, state.stop));
  if (cache != nullptr) cache->PutRefined(q_a, q_b, tag, leg);
  return leg;
}

}  // namespace

absl::Status ConfirmCheckedTour(SolveState& state) {
  // Every unchecked pair's cost is a lower bound, so once checking leaves the tour's cost
  // where it was, no unchecked leg can make it cheaper: it is the GTSP's answer on exact
  // costs. Eager costs are all checked: the first round ends it. A passable tour's checked
  // cost is exact, so the cheapest seen is kept for when the rounds run out, or stop paying.
  std::vector<int> best_passable;
  double best_passable_cost = std::numeric_limits<double>::infinity();
  int best_passable_round = 0;
  for (int round = 0;; ++round) {
    const long unchecked = state.edge_costs->num_unchecked();
    const std::vector<roadmap::PairKey> legs = LegKeys(state.tour);
    const std::vector<double> bounds = LegCosts(state, legs);
    const double bound = std::accumulate(bounds.begin(), bounds.end(), 0.0);
    TASKSEQ_ASSIGN_OR_RETURN(const bool passable, CheckLegs(state, state.tour));
    const std::vector<double> costs = LegCosts(state, legs);
    const double cost = std::accumulate(costs.begin(), costs.end(), 0.0);
    if (passable && !RoseAbove(cost, bound)) return absl::OkStatus();
    if (passable && cost < best_passable_cost) {
      if (cost < best_passable_cost * (1.0 - kLazyGain)) best_passable_round = round;
      best_passable = state.tour;
      best_passable_cost = cost;
    }
    const bool stalled =
        !best_passable.empty() && round - best_passable_round >= state.options.lazy_patience;
    if (round == state.options.lazy_rounds || stalled) {
      if (best_passable.empty()) {
        return absl::NotFoundError(
            absl::StrCat("no collision-free tour: every tour had a blocked leg after ", round,
                         " re-solves (lazy_rounds)"));
      }
      state.tour = std::move(best_passable);  // Checked and free, if perhaps not the best.
      state.result.stats.estimated_tour_cost = best_passable_cost;
      return absl::OkStatus();
    }
    state.clock.Next("gtsp");
    TASKSEQ_ASSIGN_OR_RETURN(
        const gtsp::GtspTour next,
        SolveGtsp(state, state.tour, true, ClustersOfRaisedLegs(state, legs, bounds)));
    state.Report("gtsp", round + 1, state.options.lazy_rounds, next.cost,
                 absl::StrCat(unchecked - state.edge_costs->num_unchecked(), " legs checked"));
    state.tour = next.vertices;
    state.result.stats.estimated_tour_cost = next.cost;
  }
}

absl::Status RefineTour(SolveState& state, const std::vector<int>& tour) {
  state.clock.Next("refine");
  // Legs refine independently, each from its own seed: side by side, in any order.
  std::vector<roadmap::PairKey> keys;
  std::set<roadmap::PairKey> listed;
  for (const roadmap::PairKey& key : LegKeys(tour)) {
    if (!state.refined.count(key) && listed.insert(key).second) keys.push_back(key);
  }
  // Detours cost the most to refine (straight legs need no shortcut, STOMP or fresh plan):
  // started first, they do not leave one thread finishing the longest alone.
  const auto waypoints = [&state](const roadmap::PairKey& key) {
    return state.edge_costs->estimate(key).path.size();
  };
  std::stable_sort(keys.begin(), keys.end(),
                   [&](const roadmap::PairKey& a, const roadmap::PairKey& b) {
                     return waypoints(a) > waypoints(b);
                   });
  std::vector<absl::StatusOr<refine::RefinedLeg>> legs(keys.size(),
                                                       absl::CancelledError("refine: cancelled"));
  std::mutex progress_mutex;
  int finished = 0;
  common::ParallelFor(static_cast<int>(keys.size()), state.options.num_threads,
                      [&](int i, int /*worker*/) {
                        if (state.stop.ShouldStop()) return;
                        legs[i] = RefineLeg(state, keys[i]);
                        std::lock_guard lock(progress_mutex);
                        state.Report("refine", ++finished, static_cast<double>(keys.size()),
                                     std::numeric_limits<double>::infinity());
                      });
  TASKSEQ_RETURN_IF_ERROR(common::StopStatus(state.stop, "refine"));
  for (size_t i = 0; i < keys.size(); ++i) {
    if (!legs[i].ok()) return legs[i].status();
    state.refined[keys[i]] = *std::move(legs[i]);
  }
  if (state.refiner.time_limits_hit() > 0) state.result.stop_reason = common::StopReason::kBudget;
  if (tour == state.tour) state.tour_refined = true;
  return absl::OkStatus();
}

double RefinedCost(const SolveState& state, const std::vector<int>& tour) {
  double total = 0.0;
  for (const roadmap::PairKey& key : LegKeys(tour)) total += state.refined.at(key).cost;
  return total;
}

absl::Status ConfirmRefinedTour(SolveState& state) {
  // The first re-solve searches the whole tour; in windows, each later one searches only round
  // the legs whose costs the round before changed (checked, or refined): elsewhere the tour is
  // what a search on the same costs left.
  std::vector<int> changed;
  for (int round = 0; round < state.options.confirmation_rounds; ++round) {
    state.clock.Next("confirm");
    TASKSEQ_ASSIGN_OR_RETURN(const gtsp::GtspTour next,
                             SolveGtsp(state, state.tour, true, changed));
    TASKSEQ_RETURN_IF_ERROR(common::StopStatus(state.stop, "confirm"));
    ++state.result.stats.confirmation_rounds;
    state.Report("confirm", round + 1, state.options.confirmation_rounds,
                 RefinedCost(state, state.tour));
    if (next.vertices == state.tour) break;
    // A leg new to the tour is checked first; a blocked one sends the GTSP round again.
    const std::vector<roadmap::PairKey> legs = LegKeys(next.vertices);
    const std::vector<double> bounds = LegCosts(state, legs);
    TASKSEQ_ASSIGN_OR_RETURN(const bool passable, CheckLegs(state, next.vertices));
    if (!passable) {
      changed = ClustersOfRaisedLegs(state, legs, bounds);
      continue;
    }
    changed = ClustersAtEnds(state, legs, [&](size_t i) { return !state.refined.count(legs[i]); });
    TASKSEQ_RETURN_IF_ERROR(RefineTour(state, next.vertices));
    if (RefinedCost(state, next.vertices) >= RefinedCost(state, state.tour) - 1e-12) break;
    state.tour = next.vertices;
  }
  return absl::OkStatus();
}

}  // namespace taskseq::sequencing
