#pragma once

/// @file
/// Path shortening: greedy vertex shortcuts, then random shortcuts between points anywhere
/// along the path, each accepted only if its straight motion is free. The result is never
/// longer than the input and joins the same end points.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/collision/motion_checker.h"
#include "core/common/termination.h"

namespace taskseq::refine {

/// Options of ShortenPath.
struct ShortcutOptions {
  int random_attempts = 150;  ///< Random shortcuts tried after the greedy pass.
  uint64_t seed = 1;
};

/// The shortened path. `motion` decides which straight motions are free.
std::vector<Eigen::VectorXd> ShortenPath(const std::vector<Eigen::VectorXd>& path,
                                         const collision::MotionChecker& motion,
                                         const ShortcutOptions& options = {},
                                         const common::Termination& stop = {});

}  // namespace taskseq::refine
