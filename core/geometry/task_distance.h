#pragma once

/// @file
/// The task-space distance of the seed paper's eq. (1):
///   d(h1, h2) = sqrt(e_t^2 + lambda * e_r^2),
/// e_t = |t2 - t1| [m], e_r = acos((trace(R1^T R2) - 1) / 2) [rad].

#include "core/geometry/pose.h"

namespace taskseq::geometry {

/// Translation error e_t [m] between two poses.
double TranslationError(const Pose& X_WK1, const Pose& X_WK2);

/// Rotation angle e_r [rad] in [0, pi] of R1^T R2. Computed from the quaternion product
/// (2 atan2(|v|, |w|)), which equals eq. (1)'s acos form but never produces NaN and stays
/// accurate near 0 and pi.
double RotationError(const Pose& X_WK1, const Pose& X_WK2);

/// Eq. (1). `lambda` [m^2/rad^2] weighs rotation against translation; with
/// `position_only` the rotation term is dropped (arms that cannot control orientation).
double TaskDistance(const Pose& X_WK1, const Pose& X_WK2, double lambda, bool position_only);

}  // namespace taskseq::geometry
