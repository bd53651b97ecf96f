#pragma once

/// @file
/// Step 2 of the method: edge-cost estimation. For every correlated pair of configurations,
/// the length of a collision-free joint-space path between them: the straight segment
/// when it is free (then it is the exact optimum), otherwise the shortest path through the
/// roadmap, found by lazy search (LazySP): A* towards a source's targets, keyed by the joint
/// distance to the nearest (Dijkstra when they are many), as if every edge not known blocked
/// were free; then only the found paths' edges are checked, and the search repeats round
/// those found blocked until a path checks out (so every edge it returns is checked, and in
/// clutter it checks the edges of a few candidate paths, not every edge it reaches). Shortening the
/// paths is refinement's job (step 4): on the planar benchmark it makes the estimates 0.7 % closer
/// to the geodesics but costs 15x the collision checks.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include "absl/status/statusor.h"

#include "core/collision/motion_checker.h"
#include "core/common/progress.h"
#include "core/common/termination.h"
#include "core/roadmap/roadmap.h"

namespace taskseq::roadmap {

/// Options of EstimateEdgeCosts.
struct EdgeCostOptions {
  int attach_neighbours = 16;         ///< Roadmap nodes each configuration connects to.
  double attach_radius_factor = 1.5;  ///< Their radius, times the roadmap's.
  bool try_straight = true;           ///< Test the straight segment first.
  bool shortcut = false;              ///< Shorten roadmap paths by straight skips.
  /// Lazy rounds a source's search makes (each checks only its paths' edges) before it
  /// checks every edge it settles a node through; 0: that from the start.
  int lazy_rounds = 24;
  int num_threads = 0;  ///< 0: all cores. Results do not depend on it.
};

/// The estimate for one pair.
struct CostEstimate {
  double cost = std::numeric_limits<double>::infinity();  ///< Path length [rad]; inf: none.
  bool straight = false;                                  ///< The straight segment is free.
  std::vector<Eigen::VectorXd> path;                      ///< From the first to the second.
  std::string reason;                                     ///< Why there is no path.
};

/// Counters of one estimation.
struct EdgeCostStats {
  long pairs = 0;
  long straight = 0;     ///< Pairs whose straight segment is free.
  long via_roadmap = 0;  ///< Pairs joined through the roadmap.
  long no_path = 0;
  long searches = 0;       ///< Roadmap searches (a source's lazy rounds each count).
  long edges_checked = 0;  ///< Roadmap edges whose verdict this call established.
  long collision_checks = 0;
  double time_s = 0.0;
};

/// Estimates for `pairs` (indices into `configs`, each unordered pair once), in order.
struct EdgeCosts {
  std::vector<CostEstimate> estimates;
  EdgeCostStats stats;
};

/// Estimates every pair. Thread count never changes the result. Progress stage
/// "edge costs". On cancellation returns Cancelled (a partial cost table is useless to
/// the GTSP); every configuration must be collision-free (InvalidArgument otherwise).
absl::StatusOr<EdgeCosts> EstimateEdgeCosts(const Roadmap& roadmap,
                                            const collision::MotionChecker& motion,
                                            const std::vector<Eigen::VectorXd>& configs,
                                            const std::vector<std::pair<int, int>>& pairs,
                                            const EdgeCostOptions& options = {},
                                            const common::Termination& stop = {},
                                            const common::ProgressSink& progress = {});

/// Greedy shortcutting: from each kept point, skip to the farthest later point reachable
/// by a free straight motion (tried nearest-first, stopping at the first blocked one).
/// The result is never longer than `path`.
std::vector<Eigen::VectorXd> ShortcutPath(const std::vector<Eigen::VectorXd>& path,
                                          const collision::MotionChecker& motion);

}  // namespace taskseq::roadmap
