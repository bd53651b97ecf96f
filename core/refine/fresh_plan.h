#pragma once

/// @file
/// A fresh point-to-point plan with OMPL's RRTConnect, over our checker at the given
/// motion resolution, then simplified. Refinement uses it to repair a leg whose roadmap
/// path fails fine validation, and to try to beat a refined leg.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/collision/motion_checker.h"
#include "core/common/termination.h"

namespace taskseq::refine {

/// A collision-free path q_a -> q_b valid at `motion`'s resolution, or nothing if none was
/// found within `time_limit_s` (or before `stop`). Deterministic for a seed unless the time
/// limit binds; plans run one at a time in a process (OMPL's seeding is process-wide).
std::optional<std::vector<Eigen::VectorXd>> PlanFresh(const Eigen::VectorXd& q_a,
                                                      const Eigen::VectorXd& q_b,
                                                      const collision::MotionChecker& motion,
                                                      double time_limit_s, uint64_t seed,
                                                      const common::Termination& stop = {});

}  // namespace taskseq::refine
