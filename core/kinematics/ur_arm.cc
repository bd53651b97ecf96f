#include "core/kinematics/ur_arm.h"

#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "core/kinematics/axis_geometry.h"
#include "core/kinematics/joint_space.h"

namespace taskseq::kinematics {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
constexpr double kStructureTolerance = 1e-6;
constexpr double kHalfPi = std::numbers::pi / 2;

// One DH link: Rz(theta) Tz(d) Tx(a) Rx(alpha).
Eigen::Isometry3d DhLink(double theta, double d, double a, double alpha) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = RotZ(theta);
  X.translation() = X.linear() * Eigen::Vector3d(a, 0, 0) + Eigen::Vector3d(0, 0, d);
  X.linear() = X.linear() * RotX(alpha);
  return X;
}

Eigen::Isometry3d UrFlange(const UrParameters& p, const Vector6d& t) {
  return DhLink(t[0], p.d1, 0, kHalfPi) * DhLink(t[1], 0, p.a2, 0) * DhLink(t[2], 0, p.a3, 0) *
         DhLink(t[3], p.d4, 0, kHalfPi) * DhLink(t[4], p.d5, 0, -kHalfPi) *
         DhLink(t[5], p.d6, 0, 0);
}

// Pick the sign of a DH length so the joint offset stays within [-pi/2, pi/2].
void SplitLength(double length, double angle, double& a, double& theta) {
  a = length;
  theta = angle;
  if (std::abs(WrapToPi(theta)) > kHalfPi) {
    a = -length;
    theta = theta + std::numbers::pi;
  }
  theta = WrapToPi(theta);
}

}  // namespace

Eigen::Isometry3d CalcUrToolPose(const UrArm& arm, const Vector6d& q) {
  return arm.X_BO * UrFlange(arm.params, ToModelJoints(arm.offsets, arm.signs, q)) * arm.X_ET;
}

void SolveUrIk(const UrArm& arm, const Eigen::Isometry3d& X_BT, Ik6Solutions& out) {
  out.clear();
  const UrParameters& p = arm.params;
  const Eigen::Isometry3d X_OE = arm.X_BO.inverse() * X_BT * arm.X_ET.inverse();
  const Eigen::Matrix3d& R = X_OE.linear();
  // Origin of DH frame 5 (axes 5 and 6 meet there); its offset along z1 is d4.
  const Eigen::Vector3d p5 = X_OE.translation() - p.d6 * R.col(2);
  const double r = std::hypot(p5.x(), p5.y());
  if (r < std::abs(p.d4) - 1e-12 || r == 0.0) return;
  const double phi = std::atan2(p5.y(), p5.x());
  const double lean = SafeAsin(p.d4 / r);
  for (const double t1 : {phi + lean, phi + std::numbers::pi - lean}) {
    const Eigen::Matrix3d R01 = RotZ(t1) * RotX(kHalfPi);
    const Eigen::Vector3d p5_1 = R01.transpose() * (p5 - Eigen::Vector3d(0, 0, p.d1));
    // R16 = Rz(t2 + t3 + t4) Ry(-t5) Rz(t6).
    EulerZyz wrist[2];
    const int n = DecomposeZyz(R01.transpose() * R, wrist);
    for (int w = 0; w < n; ++w) {
      const double t234 = wrist[w].alpha;
      const double t5 = -wrist[w].beta;
      const double t6 = wrist[w].gamma;
      // z4 in frame 1 is (sin t234, -cos t234, 0); frame 4's origin is d5 back along it.
      const double u = p5_1.x() - p.d5 * std::sin(t234);
      const double v = p5_1.y() + p.d5 * std::cos(t234);
      const double cos_t3 = (u * u + v * v - p.a2 * p.a2 - p.a3 * p.a3) / (2.0 * p.a2 * p.a3);
      const double t3_0 = SafeAcos(cos_t3);
      if (std::isnan(t3_0)) continue;
      for (const double t3 : {t3_0, -t3_0}) {
        const double t2 =
            std::atan2(v, u) - std::atan2(p.a3 * std::sin(t3), p.a2 + p.a3 * std::cos(t3));
        const Vector6d t(t1, t2, t3, t234 - t2 - t3, t5, t6);
        out.push_back(FromModelJoints(arm.offsets, arm.signs, t));
        if (t3_0 == 0.0) break;
      }
    }
    if (std::abs(lean - kHalfPi) < 1e-15) break;  // Both shoulder branches coincide.
  }
}

absl::Status CheckUrMatchesChain(const UrArm& arm, const SerialChain& chain, double tolerance,
                                 int samples) {
  if (absl::Status s = CheckSixRotaryJoints(chain); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("UR model: ", s.message()));
  }
  return CheckFkAgreement(
      chain, [&](const Eigen::VectorXd& q) { return CalcUrToolPose(arm, Vector6d(q)); }, "UR model",
      tolerance, samples);
}

absl::StatusOr<UrArm> FitUrArm(const SerialChain& chain, double tolerance) {
  const auto fail = [](const std::string& why) {
    return absl::InvalidArgumentError(absl::StrCat("not a UR arm: ", why));
  };
  if (absl::Status s = CheckSixRotaryJoints(chain); !s.ok()) {
    return fail(std::string(s.message()));
  }
  const AxisRelations ax(JointAxesAtZero(chain), kStructureTolerance);
  const auto& u = [&](int i) -> const Eigen::Vector3d& { return ax[i].direction_B; };
  if (!ax.Perpendicular(0, 1)) return fail("axes 1 and 2 are not perpendicular");
  if (!ax.Parallel(1, 2) || !ax.Parallel(1, 3)) return fail("axes 2, 3 and 4 are not parallel");
  if (!ax.Perpendicular(3, 4) || !ax.Perpendicular(4, 5)) {
    return fail("axes 4-5 and 5-6 are not perpendicular");
  }
  const ClosestPoints c12 = LineClosestPoints(ax[0], ax[1]);
  const ClosestPoints c45 = LineClosestPoints(ax[3], ax[4]);
  const ClosestPoints c56 = LineClosestPoints(ax[4], ax[5]);
  if (c12.distance > kStructureTolerance) return fail("axes 1 and 2 do not intersect");
  if (c45.distance > kStructureTolerance) return fail("axes 4 and 5 do not intersect");
  if (c56.distance > kStructureTolerance) return fail("axes 5 and 6 do not intersect");

  UrArm arm;
  Eigen::Matrix3d R_BO;
  R_BO.col(2) = u(0);
  R_BO.col(1) = -u(1);
  R_BO.col(0) = R_BO.col(1).cross(u(0));
  const Eigen::Vector3d o_B = ax[0].point_B - ax[0].point_B.dot(u(0)) * u(0);
  arm.X_BO.linear() = R_BO;
  arm.X_BO.translation() = o_B;
  // Frame 1 at theta1 = 0, in B: x1 = x0, y1 = z0, z1 = axis 2.
  const Eigen::Vector3d x1 = R_BO.col(0);
  const Eigen::Vector3d y1 = R_BO.col(2);
  const Eigen::Vector3d z1 = u(1);
  const Eigen::Vector3d O1 = c12.on_b;
  UrParameters& p = arm.params;
  p.d1 = (O1 - o_B).dot(u(0));
  const Eigen::Vector3d v23 = ax[2].point_B - O1;
  const Eigen::Vector3d v34 = ax[3].point_B - ax[2].point_B;
  double t2 = 0.0;
  SplitLength(std::hypot(v23.dot(x1), v23.dot(y1)), std::atan2(v23.dot(y1), v23.dot(x1)), p.a2, t2);
  double t23 = 0.0;
  SplitLength(std::hypot(v34.dot(x1), v34.dot(y1)), std::atan2(v34.dot(y1), v34.dot(x1)), p.a3,
              t23);
  const double t3 = WrapToPi(t23 - t2);
  if (std::abs(p.a2) < kStructureTolerance || std::abs(p.a3) < kStructureTolerance) {
    return fail("axes 2, 3 and 4 are not spread apart");
  }
  arm.signs[2] = u(2).dot(z1) > 0 ? 1.0 : -1.0;
  arm.signs[3] = u(3).dot(z1) > 0 ? 1.0 : -1.0;
  const Eigen::Vector3d P45 = 0.5 * (c45.on_a + c45.on_b);
  const Eigen::Vector3d P56 = 0.5 * (c56.on_a + c56.on_b);
  p.d4 = (P45 - O1).dot(z1);
  const double t234 = std::atan2(u(4).dot(x1), -u(4).dot(y1));
  const double t4 = WrapToPi(t234 - t2 - t3);
  p.d5 = (P56 - P45).dot(u(4));
  const Eigen::Matrix3d R_B4 = R_BO * RotX(kHalfPi) * RotZ(t234) * RotX(kHalfPi);
  const Eigen::Vector3d v6 = R_B4.transpose() * u(5);
  const double t5 = std::atan2(-v6.x(), v6.y());
  const Eigen::Isometry3d X_BT0 = chain.CalcToolPose(Eigen::VectorXd::Zero(6));
  p.d6 = (X_BT0.translation() - P56).dot(u(5));
  const Vector6d t_zero(0.0, t2, t3, t4, t5, 0.0);
  for (int i = 0; i < 6; ++i) arm.offsets[i] = -t_zero[i];
  arm.X_ET = UrFlange(p, t_zero).inverse() * arm.X_BO.inverse() * X_BT0;
  auto status = CheckUrMatchesChain(arm, chain, tolerance);
  if (!status.ok()) return fail(std::string(status.message()));
  return arm;
}

}  // namespace taskseq::kinematics
