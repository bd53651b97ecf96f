#pragma once

/// @file
/// Validates straight joint-space motions q_a -> q_b by sampling configurations at a
/// joint-space resolution: the end points first, then by bisection (midpoint, quarter
/// points, ...), so that a collision in the middle of a motion is found early.

#include <atomic>

#include <Eigen/Core>

#include "core/collision/checkers.h"
#include "core/kinematics/joint_space.h"

namespace taskseq::collision {

/// Straight-motion validity over a ConfigurationChecker. Thread-safe; keeps references to
/// `space` and `checker`, which must outlive it.
class MotionChecker {
 public:
  /// `resolution` [rad]: the largest joint-space distance between checked configurations.
  MotionChecker(const kinematics::JointSpace& space, const ConfigurationChecker& checker,
                double resolution = kDefaultResolution);

  /// Default resolution: 0.01 rad (0.57 deg) of joint-space path between checks.
  static constexpr double kDefaultResolution = 0.01;

  /// True if every configuration on the motion, sampled at the resolution, is free.
  bool IsFree(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b) const;

  /// Like IsFree, but skips the end points (for edges whose ends are known to be free).
  bool IsInteriorFree(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b) const;

  /// The resolution [rad].
  double resolution() const { return resolution_; }

  /// The joint space motions are interpolated in.
  const kinematics::JointSpace& space() const { return space_; }

  /// The configuration checker underneath.
  const ConfigurationChecker& checker() const { return checker_; }

  /// Motions checked, and how many of them were found in collision.
  long num_motions() const { return motions_.load(std::memory_order_relaxed); }
  long num_invalid() const { return invalid_.load(std::memory_order_relaxed); }

 private:
  const kinematics::JointSpace& space_;
  const ConfigurationChecker& checker_;
  double resolution_;
  mutable std::atomic<long> motions_{0};
  mutable std::atomic<long> invalid_{0};
};

}  // namespace taskseq::collision
