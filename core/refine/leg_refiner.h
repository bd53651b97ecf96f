#pragma once

/// @file
/// Step 4 of the method for one leg: its roadmap path repaired where it fails the fine
/// resolution, shortened, smoothed by STOMP, and replaced by a fresh RRTConnect plan when
/// that is shorter; the result validated at the fine resolution.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include "absl/status/statusor.h"

#include "core/collision/motion_checker.h"
#include "core/common/termination.h"
#include "core/refine/shortcut.h"
#include "core/refine/stomp.h"

namespace taskseq::refine {

/// A refined leg: its dense path from the first configuration to the second, and length.
struct RefinedLeg {
  std::vector<Eigen::VectorXd> path;
  double cost = 0.0;  ///< [rad]
};

/// How legs are refined.
struct LegRefineOptions {
  ShortcutOptions shortcut;
  StompOptions stomp;
  bool smooth = true;  ///< Run STOMP after shortcutting.
  /// RRTConnect iterations of the fresh plan that may replace a refined leg; 0: none.
  long fresh_plan_iterations = 200;
  /// A fresh plan is tried only on a leg longer than its straight line by more than this
  /// fraction: closer, it has little to gain and costs more than the rest of the refinement.
  double fresh_plan_min_excess = 0.05;
  /// Outer safety stop [s] of each fresh plan (repairs get 25x): reported when it binds.
  double fresh_plan_time_limit_s = 0.2;
  /// Motion resolution [rad] the fresh plan searches and is shortened at (no finer than the
  /// fine one): it is only a candidate, used when it is shorter and passes the fine resolution.
  double fresh_plan_resolution = collision::MotionChecker::kDefaultResolution;
};

/// Refines legs at one fine resolution. Immutable, so thread-safe.
class LegRefiner {
 public:
  LegRefiner(const collision::MotionChecker& fine, const LegRefineOptions& options)
      : fine_(fine),
        options_(options),
        search_(fine.space(), fine.checker(),
                std::max(fine.resolution(), options.fresh_plan_resolution)) {}

  /// The refined leg from `rough` (a path valid at a coarser resolution); `seed` decides
  /// every random choice; the leg passes `fine`'s resolution inside the limits. NotFound when
  /// no valid leg was found (Internal for an empty `rough`); Cancelled or DeadlineExceeded
  /// when `stop` trips on the way.
  absl::StatusOr<RefinedLeg> Refine(const std::vector<Eigen::VectorXd>& rough, uint64_t seed,
                                    const common::Termination& stop) const;

  /// Everything a refined leg depends on besides its rough path and seed, for cache keys.
  std::string cache_tag() const;

  /// Fresh plans that the outer time limit stopped, so far (they may make results vary).
  long time_limits_hit() const { return time_limits_hit_.load(std::memory_order_relaxed); }

 private:
  std::vector<Eigen::VectorXd> Repair(const std::vector<Eigen::VectorXd>& rough, uint64_t seed,
                                      const common::Termination& stop) const;
  std::vector<Eigen::VectorXd> Plan(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b,
                                    const collision::MotionChecker& motion, long iterations,
                                    double time_limit_s, uint64_t seed,
                                    const common::Termination& stop) const;
  std::vector<Eigen::VectorXd> ShortenAndRepair(const std::vector<Eigen::VectorXd>& rough,
                                                uint64_t seed,
                                                const common::Termination& stop) const;
  std::vector<Eigen::VectorXd> FreshCandidate(const std::vector<Eigen::VectorXd>& path,
                                              uint64_t seed, const common::Termination& stop) const;

  const collision::MotionChecker& fine_;
  const LegRefineOptions options_;
  const collision::MotionChecker search_;  // the fresh plan's resolution
  mutable std::atomic<long> time_limits_hit_{0};
};

}  // namespace taskseq::refine
