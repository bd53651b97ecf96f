#pragma once

/// @file
/// The seed paper's Algorithm 1: every configuration that puts the arm in the same place
/// as q, i.e. q wrapped to [-pi, pi) and shifted by k * 2pi on each limited revolute joint,
/// for every integer k that keeps the joint inside its limits.

#include <vector>

#include <Eigen/Core>

#include "core/kinematics/joint_space.h"

namespace taskseq::kinematics {

/// Returns all 2pi copies of q inside `space`'s limits (closed, widened by `tolerance`;
/// a copy within the tolerance outside is clamped onto the limit). Continuous joints give
/// one copy, wrapped; prismatic joints are kept as they are. Empty if some joint has no
/// copy inside its limits. The order is lexicographic in the shifts, lowest first.
std::vector<Eigen::VectorXd> TorusCopies(const JointSpace& space, const Eigen::VectorXd& q,
                                         double tolerance = 1e-9);

/// How many copies TorusCopies gives, without making them (to charge their memory first).
double TorusCopyCount(const JointSpace& space, const Eigen::VectorXd& q, double tolerance = 1e-9);

}  // namespace taskseq::kinematics
