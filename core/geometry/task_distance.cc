#include "core/geometry/task_distance.h"

#include <cmath>

namespace taskseq::geometry {

double TranslationError(const Pose& X_WK1, const Pose& X_WK2) {
  return (X_WK2.translation() - X_WK1.translation()).norm();
}

double RotationError(const Pose& X_WK1, const Pose& X_WK2) {
  const Eigen::Quaterniond R_K1K2 = X_WK1.rotation().conjugate() * X_WK2.rotation();
  return 2.0 * std::atan2(R_K1K2.vec().norm(), std::abs(R_K1K2.w()));
}

double TaskDistance(const Pose& X_WK1, const Pose& X_WK2, double lambda, bool position_only) {
  const double e_t = TranslationError(X_WK1, X_WK2);
  if (position_only || lambda == 0.0) return e_t;
  const double e_r = RotationError(X_WK1, X_WK2);
  return std::sqrt(e_t * e_t + lambda * e_r * e_r);
}

}  // namespace taskseq::geometry
