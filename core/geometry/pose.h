#pragma once

/// @file
/// Frames: W world, B robot base, T tool centre point, K a task's target frame.
/// A Pose is a rigid transform X_AB (position p_AB [m] and unit quaternion R_AB).

#include "absl/strings/string_view.h"

#include <Eigen/Geometry>
#include "absl/status/statusor.h"

namespace taskseq::geometry {

/// A rigid transform X_AB: where frame B is, seen from frame A. Value type; copyable.
class Pose {
 public:
  /// The identity transform.
  Pose() = default;

  /// From a position [m] and a quaternion that must already be unit (checked in debug).
  Pose(const Eigen::Vector3d& p_AB, const Eigen::Quaterniond& R_AB);

  /// Validates task-pose input (x, y, z, qx, qy, qz, qw): every number must be finite and
  /// the quaternion norm within 1e-3 of 1 (it is then normalised). Errors are
  /// InvalidArgument and start with `field`, then the part as the job's message names it:
  /// "tasks[3].pose.orientation: quaternion norm is 0", "tasks[3].pose.position.x: ...".
  static absl::StatusOr<Pose> FromQuaternion(double x, double y, double z, double qx, double qy,
                                             double qz, double qw,
                                             absl::string_view field = "pose");

  /// A pose with identity rotation at `p_AB`.
  static Pose FromTranslation(const Eigen::Vector3d& p_AB);

  /// From a rigid Eigen isometry (its linear part must be a rotation).
  static Pose FromIsometry(const Eigen::Isometry3d& X_AB);

  /// Position of B's origin in A [m].
  const Eigen::Vector3d& translation() const { return p_AB_; }

  /// Orientation of B in A, unit norm.
  const Eigen::Quaterniond& rotation() const { return R_AB_; }

  /// The same transform as an Eigen isometry.
  Eigen::Isometry3d ToIsometry() const;

  /// Composition: X_AC = X_AB * X_BC.
  Pose operator*(const Pose& X_BC) const;

  /// X_BA, the inverse transform.
  Pose Inverse() const;

  /// Maps a point p_BQ to p_AQ.
  Eigen::Vector3d operator*(const Eigen::Vector3d& p_BQ) const;

 private:
  Eigen::Vector3d p_AB_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_AB_ = Eigen::Quaterniond::Identity();
};

/// Tolerance on |‖q‖ - 1| that FromQuaternion accepts before normalising.
inline constexpr double kQuaternionNormTolerance = 1e-3;

}  // namespace taskseq::geometry
