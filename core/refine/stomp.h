#pragma once

/// @file
/// STOMP (Kalakrishnan et al., ICRA 2011): stochastic trajectory optimisation. Noisy
/// copies of a fixed-end trajectory, drawn from the inverse of a finite-difference
/// smoothness metric, are scored per waypoint (here: path length plus a collision
/// penalty); the update is their probability-weighted noise, smoothed by the same metric.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/collision/motion_checker.h"
#include "core/common/termination.h"

namespace taskseq::refine {

/// Options of SmoothPath.
struct StompOptions {
  int waypoints = 32;  ///< Trajectory samples, end points included.
  int iterations = 40;
  /// Iterations in a row that may find no cheaper valid trajectory before the search ends
  /// (converged: a leg it cannot shorten costs a fraction of the iterations).
  int stall_iterations = 10;
  int rollouts = 12;             ///< Noisy trajectories per iteration.
  double noise_stddev = 0.08;    ///< [rad], scales the smooth noise.
  double collision_cost = 20.0;  ///< Per waypoint in collision [rad-equivalent].
  double smoothness_weight = 0.02;
  double sensitivity = 10.0;  ///< h of the paper's exp(-h (S - min) / (max - min)).
  uint64_t seed = 1;
};

/// What SmoothPath did.
struct StompResult {
  std::vector<Eigen::VectorXd> path;  ///< The best collision-free trajectory found.
  double length = 0.0;                ///< Its length [rad].
  bool improved = false;              ///< False: no valid trajectory beat the input.
};

/// Optimises `path` (end points fixed). Candidates are screened at `search`'s resolution;
/// the returned path's waypoints and segments are free at `fine`'s: the cheapest candidate
/// that passes it (when nothing better does, the input resampled, or the input itself).
/// `search` and `fine` share one space and checker.
StompResult SmoothPath(const std::vector<Eigen::VectorXd>& path,
                       const collision::MotionChecker& search, const collision::MotionChecker& fine,
                       const StompOptions& options = {}, const common::Termination& stop = {});

}  // namespace taskseq::refine
