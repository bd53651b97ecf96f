#pragma once

/// @file
/// The two validity seams of the method (after OMPL's StateValidityChecker and
/// MotionValidator): is a configuration collision-free, and is a straight joint-space
/// motion. Both are const and thread-safe and count their work.

#include <atomic>

#include <Eigen/Core>

namespace taskseq::collision {

/// Decides whether one configuration q is collision-free (within limits is the caller's
/// concern). Implementations must be thread-safe.
class ConfigurationChecker {
 public:
  virtual ~ConfigurationChecker() = default;

  /// True if the robot at q touches nothing it must not.
  virtual bool IsFree(const Eigen::VectorXd& q) const = 0;

  /// Number of IsFree calls so far.
  long num_checks() const { return checks_.load(std::memory_order_relaxed); }

 protected:
  /// Implementations call this once per check.
  void CountCheck() const { checks_.fetch_add(1, std::memory_order_relaxed); }

 private:
  mutable std::atomic<long> checks_{0};
};

}  // namespace taskseq::collision
