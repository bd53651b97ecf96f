#pragma once

/// @file
/// The stages of a solve, in the order the method runs them. Each reads and writes one
/// SolveState, reports its own progress and timing, and returns an error only for what
/// ends the solve (bad input, a stop before a refined tour exists, memory, no tour).

#include <algorithm>
#include <set>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#include "core/gtsp/instance.h"
#include "core/gtsp/solver.h"
#include "core/gtsp/tour.h"
#include "core/kinematics/joint_space.h"
#include "core/sequencing/correlation.h"
#include "core/sequencing/solve_state.h"

namespace taskseq::sequencing {

/// IK of every task, the 2pi copies of each solution (with `torus_copies`), the collision
/// filter; tasks left without a configuration are reported unreachable. Fills
/// state.configs and state.clusters.
absl::Status ComputeConfigurations(SolveState& state, bool torus_copies);

/// The problem's roadmap, or one built for this solve (charged to the memory budget).
absl::Status BuildRoadmap(SolveState& state);

/// The edge-cost oracle the options ask for: lazy for arms beyond 3 joints unless told.
absl::Status MakeEdgeCosts(SolveState& state, bool lazy);

/// Step 1: task correlation. Adds every configuration pair of the correlated task pairs
/// (and every configuration with home) to the edge costs, charging them first.
absl::Status CorrelatePairs(SolveState& state, const CorrelationOptions& correlation);

/// The task pairs consecutive in the cyclic cluster `order` (the seed's) get all their
/// configuration pairs too, so the GTSP's instance holds the seed tour: a nearest-neighbour
/// relation need not contain every leg of a TSP tour. Those not correlated yet are charged
/// first.
absl::Status CorrelateConsecutive(SolveState& state, const std::vector<int>& order);

/// Whether the checked `cost` of a leg rose above its `bound`, past rounding (an infinite one
/// did).
inline bool RoseAbove(double cost, double bound) {
  return cost > bound + 1e-9 * std::max(1.0, bound);
}

/// The checked legs of `state` that cost more than their joint distance (blocked straight:
/// detours, or no path) and whose straight motion is the same in `other`: blocked there too.
std::vector<ConfigurationLeg> RaisedLegsSharedWith(const SolveState& state,
                                                   const kinematics::JointSpace& other);

/// Checks the added pairs among state.raised_elsewhere (ends matched to this solve's
/// configurations), so that the first GTSP solve prices what another solve learned in a lazy
/// round a leg.
absl::Status CheckRaisedLegs(SolveState& state);

/// The GTSP options of this solve (mode, seed, time limit, threads, home first).
gtsp::GtspOptions GtspOptionsOf(const SolveState& state);

/// Solves `instance`; a time limit that binds (not the solve's own stop) marks the result.
absl::StatusOr<gtsp::GtspTour> RunGtsp(SolveState& state, const gtsp::GtspInstance& instance,
                                       const gtsp::GtspOptions& options);

/// Whether the GTSP is solved in windows along the warm tour (hundreds of clusters; see
/// gtsp_windows.h) rather than whole.
bool SolvesInWindows(const SolveState& state);

/// Step 3: the GTSP over the clusters, on the edge costs (refined costs where a leg has been
/// refined), from `warm`. A re-solve (`resolve`, after a few costs changed) is brief; in
/// windows it searches only round `changed` (clusters; every window when empty).
absl::StatusOr<gtsp::GtspTour> SolveGtsp(SolveState& state, const std::vector<int>& warm,
                                         bool resolve, const std::vector<int>& changed = {});

/// The clusters in the order of the task-space TSP tour (RoboTSP's), or of the problem's
/// warm-start order with `use_warm_start`.
absl::StatusOr<std::vector<int>> TaskSpaceClusterOrder(SolveState& state, bool use_warm_start);

/// The best configuration per cluster for a fixed cyclic cluster order, by joint distance,
/// never joining a `blocked` pair (a layered shortest path); empty when no choice avoids them.
/// Cancelled or DeadlineExceeded when the solve's stop trips first.
absl::StatusOr<std::vector<int>> BestConfigurationsForOrder(
    const SolveState& state, const std::vector<int>& order,
    const std::set<roadmap::PairKey>& blocked);

/// Lazy confirmation of the GTSP's tour: its unchecked legs are estimated and the GTSP
/// re-solved on what was learned until its tour uses checked legs only (at most
/// options.lazy_rounds re-solves, or options.lazy_patience in a row that find no cheaper
/// passable tour; then the cheapest passable tour it checked is kept).
absl::Status ConfirmCheckedTour(SolveState& state);

/// Step 4: refines every leg of `tour` not refined yet (the leg cache first).
absl::Status RefineTour(SolveState& state, const std::vector<int>& tour);

/// The tour's cost by its refined legs [rad].
double RefinedCost(const SolveState& state, const std::vector<int>& tour);

/// Re-solves the GTSP with refined costs in place of estimates while that gives a shorter
/// refined tour (at most options.confirmation_rounds times; in windows, each re-solve after the
/// first searches round the legs the one before changed).
absl::Status ConfirmRefinedTour(SolveState& state);

/// Fills state.result from the refined tour: stops from home, dense legs, stats.
SequencingResult TakeResult(SolveState& state);

}  // namespace taskseq::sequencing
