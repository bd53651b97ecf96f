#include "core/kinematics/axis_geometry.h"

#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/common/random.h"

namespace taskseq::kinematics {

std::vector<JointAxis> JointAxesAtZero(const SerialChain& chain) {
  std::vector<Eigen::Isometry3d> X_BL;
  chain.CalcLinkPoses(Eigen::VectorXd::Zero(chain.dof()), X_BL);
  std::vector<JointAxis> axes;
  for (int i = 0; i < chain.dof(); ++i) {
    const ChainJoint& j = chain.joints()[i];
    const Eigen::Isometry3d X_BJ = X_BL[i] * j.X_PJ;
    axes.push_back({(X_BJ.linear() * j.axis_J).normalized(), X_BJ.translation()});
  }
  return axes;
}

ClosestPoints LineClosestPoints(const JointAxis& a, const JointAxis& b) {
  const Eigen::Vector3d w = a.point_B - b.point_B;
  const double ab = a.direction_B.dot(b.direction_B);
  const double d = a.direction_B.dot(w);
  const double e = b.direction_B.dot(w);
  const double denom = 1.0 - ab * ab;
  double s = 0.0;
  double t = e;
  if (denom > 1e-14) {
    s = (ab * e - d) / denom;
    t = (e - ab * d) / denom;
  }
  ClosestPoints out;
  out.on_a = a.point_B + s * a.direction_B;
  out.on_b = b.point_B + t * b.direction_B;
  out.distance = (out.on_a - out.on_b).norm();
  return out;
}

int DecomposeZyz(const Eigen::Matrix3d& R, EulerZyz out[2]) {
  const double s = std::hypot(R(0, 2), R(1, 2));
  if (s > 1e-12) {
    const double beta = std::atan2(s, R(2, 2));
    const double alpha = std::atan2(R(1, 2), R(0, 2));
    const double gamma = std::atan2(R(2, 1), -R(2, 0));
    out[0] = {alpha, beta, gamma};
    out[1] = {alpha + std::numbers::pi, -beta, gamma + std::numbers::pi};
    return 2;
  }
  if (R(2, 2) > 0) {
    out[0] = {0.0, 0.0, std::atan2(R(1, 0), R(0, 0))};
  } else {
    out[0] = {0.0, std::numbers::pi, std::atan2(R(1, 0), R(1, 1))};
  }
  return 1;
}

double SafeAcos(double c) {
  if (c > 1.0 && c < 1.0 + 1e-10) return 0.0;
  if (c < -1.0 && c > -1.0 - 1e-10) return std::numbers::pi;
  return std::acos(c);
}

double SafeAsin(double s) {
  if (s > 1.0 && s < 1.0 + 1e-10) return std::numbers::pi / 2;
  if (s < -1.0 && s > -1.0 - 1e-10) return -std::numbers::pi / 2;
  return std::asin(s);
}

Eigen::Matrix<double, 6, 1> ToModelJoints(const std::array<double, 6>& offsets,
                                          const std::array<double, 6>& signs,
                                          const Eigen::Matrix<double, 6, 1>& q) {
  Eigen::Matrix<double, 6, 1> t;
  for (int i = 0; i < 6; ++i) t[i] = signs[i] * q[i] - offsets[i];
  return t;
}

Eigen::Matrix<double, 6, 1> FromModelJoints(const std::array<double, 6>& offsets,
                                            const std::array<double, 6>& signs,
                                            const Eigen::Matrix<double, 6, 1>& t) {
  Eigen::Matrix<double, 6, 1> q;
  for (int i = 0; i < 6; ++i) q[i] = WrapToPi((t[i] + offsets[i]) * signs[i]);
  return q;
}

bool AxisRelations::Parallel(int i, int j) const {
  return axes_[i].direction_B.cross(axes_[j].direction_B).norm() < tolerance_;
}

bool AxisRelations::Perpendicular(int i, int j) const {
  return std::abs(axes_[i].direction_B.dot(axes_[j].direction_B)) < tolerance_;
}

absl::Status CheckSixRotaryJoints(const SerialChain& chain) {
  if (chain.dof() != 6) {
    return absl::InvalidArgumentError(absl::StrCat(chain.dof(), " joints, not 6"));
  }
  for (const ChainJoint& j : chain.joints()) {
    if (j.type == JointType::kPrismatic) {
      return absl::InvalidArgumentError(absl::StrCat(j.name, " is prismatic"));
    }
  }
  return absl::OkStatus();
}

// Written out: the closed-form solvers call these in their inner loops.
Eigen::Matrix3d RotZ(double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}
Eigen::Matrix3d RotY(double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Eigen::Matrix3d R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}
Eigen::Matrix3d RotX(double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

absl::Status CheckFkAgreement(const SerialChain& chain,
                              const std::function<Eigen::Isometry3d(const Eigen::VectorXd&)>& fk,
                              const std::string& model, double tolerance, int samples) {
  common::Rng rng(0x5eed0f1c);
  double worst = 0.0;
  Eigen::VectorXd q_worst;
  for (int s = 0; s < samples; ++s) {
    Eigen::VectorXd q(chain.dof());
    for (int i = 0; i < q.size(); ++i) q[i] = rng.Uniform(-std::numbers::pi, std::numbers::pi);
    const Eigen::Isometry3d a = chain.CalcToolPose(q);
    const Eigen::Isometry3d b = fk(q);
    const double e_t = (a.translation() - b.translation()).norm();
    const double e_r = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
    const double e = std::max(e_t, e_r);
    if (!(e <= worst)) {
      worst = e;
      q_worst = q;
    }
  }
  if (worst <= tolerance) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      model, " and the chain disagree by ", worst, " (tolerance ", tolerance, ") at q = [",
      absl::StrJoin(q_worst.data(), q_worst.data() + q_worst.size(), ", "), "]"));
}

}  // namespace taskseq::kinematics
