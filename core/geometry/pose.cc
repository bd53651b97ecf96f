#include "core/geometry/pose.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace taskseq::geometry {

Pose::Pose(const Eigen::Vector3d& p_AB, const Eigen::Quaterniond& R_AB) : p_AB_(p_AB), R_AB_(R_AB) {
  TASKSEQ_ASSERT(std::abs(R_AB.norm() - 1.0) < 1e-9);
}

absl::StatusOr<Pose> Pose::FromQuaternion(double x, double y, double z, double qx, double qy,
                                          double qz, double qw, absl::string_view field) {
  const double values[] = {x, y, z, qx, qy, qz, qw};
  // As the job's message spells them (taskseq.v1.Pose), so a client can follow the path.
  const char* names[] = {"position.x",    "position.y",    "position.z",   "orientation.x",
                         "orientation.y", "orientation.z", "orientation.w"};
  for (int i = 0; i < 7; ++i) {
    if (!std::isfinite(values[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".", names[i], ": not a finite number (", values[i], ")"));
    }
  }
  const Eigen::Quaterniond q(qw, qx, qy, qz);
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".orientation: quaternion norm is ", norm,
                                                   ", expected 1 within ",
                                                   kQuaternionNormTolerance));
  }
  return Pose(Eigen::Vector3d(x, y, z), q.normalized());
}

Pose Pose::FromTranslation(const Eigen::Vector3d& p_AB) {
  return Pose(p_AB, Eigen::Quaterniond::Identity());
}

Pose Pose::FromIsometry(const Eigen::Isometry3d& X_AB) {
  return Pose(X_AB.translation(), Eigen::Quaterniond(X_AB.linear()).normalized());
}

Eigen::Isometry3d Pose::ToIsometry() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R_AB_.toRotationMatrix();
  X.translation() = p_AB_;
  return X;
}

Pose Pose::operator*(const Pose& X_BC) const {
  return Pose(p_AB_ + R_AB_ * X_BC.p_AB_, (R_AB_ * X_BC.R_AB_).normalized());
}

Pose Pose::Inverse() const {
  const Eigen::Quaterniond R_BA = R_AB_.conjugate();
  return Pose(-(R_BA * p_AB_), R_BA);
}

Eigen::Vector3d Pose::operator*(const Eigen::Vector3d& p_BQ) const { return p_AB_ + R_AB_ * p_BQ; }

}  // namespace taskseq::geometry
