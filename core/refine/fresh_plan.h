#pragma once

/// @file
/// A fresh point-to-point plan with OMPL's RRTConnect, over our checker at the given motion
/// resolution, then simplified. Refinement uses it to repair a leg whose roadmap path fails
/// fine validation, and to try to beat a refined leg. The bridge is torus-aware (continuous
/// joints wrap the short way, as in JointSpace) and every plan has its own seeded sampler,
/// simplifier and planner, so concurrent plans neither share nor lock anything.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include "absl/status/statusor.h"

#include "core/collision/motion_checker.h"
#include "core/common/termination.h"

namespace taskseq::refine {

/// How long a fresh plan may search.
struct FreshPlanOptions {
  /// RRTConnect iterations: the deciding bound, so a seed gives one plan on any machine load.
  long max_iterations = 1000;
  /// Outer safety stop [s]; when it is what ends the search the result says so.
  double time_limit_s = 1.0;
  uint64_t seed = 1;
};

/// A fresh plan's outcome: a path, or none, and whether the time limit cut the search short.
struct FreshPlan {
  std::vector<Eigen::VectorXd> path;  ///< Empty: none found.
  bool time_limit_hit = false;
  bool found() const { return !path.empty(); }
};

/// A collision-free path q_a -> q_b valid at `motion`'s resolution, if RRTConnect finds one
/// within the options' iterations (or before `stop`). The same seed gives the same plan.
FreshPlan PlanFresh(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b,
                    const collision::MotionChecker& motion, const FreshPlanOptions& options,
                    const common::Termination& stop = {});

}  // namespace taskseq::refine
