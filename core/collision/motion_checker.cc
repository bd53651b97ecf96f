#include "core/collision/motion_checker.h"

#include <cmath>

#include "core/common/check.h"

namespace taskseq::collision {

MotionChecker::MotionChecker(const kinematics::JointSpace& space,
                             const ConfigurationChecker& checker, double resolution)
    : space_(space), checker_(checker), resolution_(resolution) {
  TASKSEQ_DEMAND(resolution > 0.0);
}

bool MotionChecker::IsFree(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b) const {
  if (!checker_.IsFree(q_a) || !checker_.IsFree(q_b)) {
    motions_.fetch_add(1, std::memory_order_relaxed);
    invalid_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  return IsInteriorFree(q_a, q_b);
}

bool MotionChecker::IsInteriorFree(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b) const {
  motions_.fetch_add(1, std::memory_order_relaxed);
  const double length = space_.Distance(q_a, q_b);
  const auto needed = static_cast<long>(std::ceil(length / resolution_));
  if (needed <= 1) return true;
  // Bisection: 2^k segments, no longer than the resolution; sample t = 1/2, then 1/4 and
  // 3/4, then the odd eighths, ... so coarse samples across the whole motion come first.
  long segments = 1;
  while (segments < needed) segments <<= 1;
  thread_local Eigen::VectorXd delta;
  thread_local Eigen::VectorXd q;
  delta = space_.Difference(q_a, q_b);
  for (long step = segments / 2; step >= 1; step /= 2) {
    for (long k = step; k < segments; k += 2 * step) {
      q = q_a + (static_cast<double>(k) / static_cast<double>(segments)) * delta;
      space_.NormalizeInPlace(q);
      if (!checker_.IsFree(q)) {
        invalid_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
    }
  }
  return true;
}

}  // namespace taskseq::collision
