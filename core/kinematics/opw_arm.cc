#include "core/kinematics/opw_arm.h"

#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "core/kinematics/axis_geometry.h"
#include "core/kinematics/joint_space.h"

namespace taskseq::kinematics {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kStructureTolerance = 1e-6;  // [m] and [rad], before the 1e-9 FK check.

// X_OE at model joint values.
Eigen::Isometry3d OpwFlange(const OpwParameters& p, const Vector6d& t) {
  const double psi3 = std::atan2(p.a2, p.c3);
  const double k = std::hypot(p.a2, p.c3);
  const double cx1 = p.c2 * std::sin(t[1]) + k * std::sin(t[1] + t[2] + psi3) + p.a1;
  const double cz1 = p.c2 * std::cos(t[1]) + k * std::cos(t[1] + t[2] + psi3);
  const Eigen::Vector3d c =
      RotZ(t[0]) * Eigen::Vector3d(cx1, p.b, cz1) + Eigen::Vector3d(0, 0, p.c1);
  const Eigen::Matrix3d R = RotZ(t[0]) * RotY(t[1] + t[2]) * RotZ(t[3]) * RotY(t[4]) * RotZ(t[5]);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = c + p.c4 * R.col(2);
  return X;
}

}  // namespace

Eigen::Isometry3d CalcOpwToolPose(const OpwArm& arm, const Vector6d& q) {
  return arm.X_BO * OpwFlange(arm.params, ToModelJoints(arm.offsets, arm.signs, q)) * arm.X_ET;
}

void SolveOpwIk(const OpwArm& arm, const Eigen::Isometry3d& X_BT, Ik6Solutions& out) {
  out.clear();
  const OpwParameters& p = arm.params;
  const Eigen::Isometry3d X_OE = arm.X_BO.inverse() * X_BT * arm.X_ET.inverse();
  const Eigen::Matrix3d& R = X_OE.linear();
  const Eigen::Vector3d c = X_OE.translation() - p.c4 * R.col(2);
  const double r2 = c.x() * c.x() + c.y() * c.y() - p.b * p.b;
  if (r2 < -1e-12) return;
  const double r = std::sqrt(std::max(0.0, r2));
  const double psi3 = std::atan2(p.a2, p.c3);
  const double k = std::hypot(p.a2, p.c3);
  for (const double cx1 : {r, -r}) {
    const double t1 = std::atan2(c.y(), c.x()) - std::atan2(p.b, cx1);
    const double u = cx1 - p.a1;
    const double v = c.z() - p.c1;
    const double cos_beta = (u * u + v * v - p.c2 * p.c2 - k * k) / (2.0 * p.c2 * k);
    const double beta0 = SafeAcos(cos_beta);
    if (std::isnan(beta0)) continue;
    for (const double beta : {beta0, -beta0}) {
      const double t2 =
          std::atan2(u, v) - std::atan2(k * std::sin(beta), p.c2 + k * std::cos(beta));
      const double t3 = beta - psi3;
      const Eigen::Matrix3d M = (RotZ(t1) * RotY(t2 + t3)).transpose() * R;
      EulerZyz wrist[2];
      const int n = DecomposeZyz(M, wrist);
      for (int w = 0; w < n; ++w) {
        const Vector6d t(t1, t2, t3, wrist[w].alpha, wrist[w].beta, wrist[w].gamma);
        out.push_back(FromModelJoints(arm.offsets, arm.signs, t));
      }
      if (beta0 == 0.0) break;  // Elbow stretched: both branches coincide.
    }
    if (r == 0.0) break;  // Wrist centre on axis 1: the two shoulder branches coincide.
  }
}

absl::Status CheckOpwMatchesChain(const OpwArm& arm, const SerialChain& chain, double tolerance,
                                  int samples) {
  if (absl::Status s = CheckSixRotaryJoints(chain); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("OPW model: ", s.message()));
  }
  return CheckFkAgreement(
      chain, [&](const Eigen::VectorXd& q) { return CalcOpwToolPose(arm, Vector6d(q)); },
      "OPW model", tolerance, samples);
}

absl::StatusOr<OpwArm> FitOpwArm(const SerialChain& chain, double tolerance) {
  const auto fail = [](const std::string& why) {
    return absl::InvalidArgumentError(absl::StrCat("not an OPW arm: ", why));
  };
  if (absl::Status s = CheckSixRotaryJoints(chain); !s.ok()) {
    return fail(std::string(s.message()));
  }
  const AxisRelations ax(JointAxesAtZero(chain), kStructureTolerance);
  const auto& u = [&](int i) -> const Eigen::Vector3d& { return ax[i].direction_B; };
  if (!ax.Perpendicular(0, 1)) return fail("axes 1 and 2 are not perpendicular");
  if (!ax.Parallel(1, 2)) return fail("axes 2 and 3 are not parallel");
  if (!ax.Perpendicular(1, 3)) return fail("axis 4 is not perpendicular to axes 2 and 3");
  if (!ax.Perpendicular(3, 4) || !ax.Perpendicular(4, 5)) {
    return fail("the wrist axes 4-5 and 5-6 are not perpendicular");
  }
  const ClosestPoints w45 = LineClosestPoints(ax[3], ax[4]);
  if (w45.distance > kStructureTolerance) return fail("axes 4 and 5 do not intersect");
  const Eigen::Vector3d W_B = 0.5 * (w45.on_a + w45.on_b);
  const Eigen::Vector3d to_w6 = W_B - ax[5].point_B;
  if ((to_w6 - to_w6.dot(u(5)) * u(5)).norm() > kStructureTolerance) {
    return fail("axis 6 does not pass through the wrist centre of axes 4 and 5");
  }

  OpwArm arm;
  Eigen::Matrix3d R_BO;
  R_BO.col(2) = u(0);
  R_BO.col(1) = u(1);
  R_BO.col(0) = u(1).cross(u(0));
  const Eigen::Vector3d o_B = ax[0].point_B - ax[0].point_B.dot(u(0)) * u(0);
  arm.X_BO.linear() = R_BO;
  arm.X_BO.translation() = o_B;
  const auto in_O = [&](const Eigen::Vector3d& p_B) -> Eigen::Vector3d {
    return R_BO.transpose() * (p_B - o_B);
  };
  const Eigen::Vector3d p2 = in_O(ax[1].point_B);
  const Eigen::Vector3d p3 = in_O(ax[2].point_B);
  const Eigen::Vector3d W = in_O(W_B);
  OpwParameters& p = arm.params;
  p.a1 = p2.x();
  p.c1 = p2.z();
  p.b = W.y();
  p.c2 = std::hypot(p3.x() - p.a1, p3.z() - p.c1);
  if (p.c2 < kStructureTolerance) return fail("axes 2 and 3 coincide");
  // The model's q = sign * q_chain - offset, as published parameter sets give offsets.
  const double t2 = std::atan2(p3.x() - p.a1, p3.z() - p.c1);
  arm.signs[2] = u(2).dot(u(1)) > 0 ? 1.0 : -1.0;
  Eigen::Vector3d u4 = R_BO.transpose() * u(3);
  const Eigen::Vector3d j3_to_w(W.x() - p3.x(), 0.0, W.z() - p3.z());
  arm.signs[3] = j3_to_w.dot(u4) >= 0 ? 1.0 : -1.0;
  u4 *= arm.signs[3];
  const double t23 = std::atan2(u4.x(), u4.z());
  const Eigen::Vector3d x_f(std::cos(t23), 0.0, -std::sin(t23));
  p.a2 = j3_to_w.dot(x_f);
  p.c3 = j3_to_w.dot(u4);
  const Eigen::Matrix3d R_OC = RotY(t23);
  const Eigen::Vector3d v5 = R_OC.transpose() * R_BO.transpose() * u(4);
  const double t4 = std::atan2(-v5.x(), v5.y());
  const Eigen::Vector3d v6 = (R_OC * RotZ(t4)).transpose() * R_BO.transpose() * u(5);
  const double t5 = std::atan2(v6.x(), v6.z());
  const Eigen::Isometry3d X_BT0 = chain.CalcToolPose(Eigen::VectorXd::Zero(6));
  p.c4 = (in_O(X_BT0.translation()) - W).dot(R_BO.transpose() * u(5));
  // At chain zero the model sits at t = (0, t2, t23 - t2, t4, t5, 0), so offsets = -t.
  const Vector6d t_zero(0.0, t2, t23 - t2, t4, t5, 0.0);
  for (int i = 0; i < 6; ++i) arm.offsets[i] = -t_zero[i];
  arm.X_ET = OpwFlange(p, t_zero).inverse() * arm.X_BO.inverse() * X_BT0;
  auto status = CheckOpwMatchesChain(arm, chain, tolerance);
  if (!status.ok()) return fail(std::string(status.message()));
  return arm;
}

}  // namespace taskseq::kinematics
