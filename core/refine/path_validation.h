#pragma once

/// @file
/// Validation of dense joint paths at a fine resolution, inside the joint limits.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/collision/motion_checker.h"

namespace taskseq::refine {

/// OK when every waypoint is inside the limits and every segment is free at `fine`'s
/// resolution; otherwise the first problem, e.g. "segment 3: in collision".
std::string WhyPathInvalid(const std::vector<Eigen::VectorXd>& path,
                           const collision::MotionChecker& fine);

/// The first waypoint outside `space`'s limits, e.g. "waypoint 2: joint 1 ..."; "" if none.
std::string WhyOutsideLimits(const std::vector<Eigen::VectorXd>& path,
                             const kinematics::JointSpace& space);

/// True when WhyPathInvalid returns "".
inline bool IsPathValid(const std::vector<Eigen::VectorXd>& path,
                        const collision::MotionChecker& fine) {
  return WhyPathInvalid(path, fine).empty();
}

/// Re-samples a piecewise-straight path so that no two consecutive waypoints are farther
/// apart than `max_step` [rad]; the corners are kept. Each segment is cut into a power of
/// two of equal pieces, so that a MotionChecker at a resolution finer than `max_step` checks
/// the pieces at the configurations it checks the segment at.
std::vector<Eigen::VectorXd> Densify(const std::vector<Eigen::VectorXd>& path,
                                     const kinematics::JointSpace& space, double max_step);

}  // namespace taskseq::refine
