#pragma once

/// @file
/// Geometry the analytic IK models are fitted with: a chain's joint axes at q = 0, lines'
/// closest points, ZYZ Euler angles, and the FK agreement check of a model with its chain.

#include <array>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include "absl/status/status.h"

#include "core/kinematics/serial_chain.h"

namespace taskseq::kinematics {

/// A joint axis in the base frame B: a unit direction and a point on it [m].
struct JointAxis {
  Eigen::Vector3d direction_B;
  Eigen::Vector3d point_B;
};

/// The axes of every joint of `chain` at q = 0.
std::vector<JointAxis> JointAxesAtZero(const SerialChain& chain);

/// The closest points of two lines (for parallel lines, any closest pair).
struct ClosestPoints {
  Eigen::Vector3d on_a;
  Eigen::Vector3d on_b;
  double distance = 0.0;
};
ClosestPoints LineClosestPoints(const JointAxis& a, const JointAxis& b);

/// R = Rz(alpha) Ry(beta) Rz(gamma), both branches (beta >= 0 first). At a singularity
/// (|sin beta| <= 1e-12) one branch, with alpha = 0.
struct EulerZyz {
  double alpha, beta, gamma;
};
int DecomposeZyz(const Eigen::Matrix3d& R, EulerZyz out[2]);

/// Rotation by `angle` about the z (or y, x) axis.
Eigen::Matrix3d RotZ(double angle);
Eigen::Matrix3d RotY(double angle);
Eigen::Matrix3d RotX(double angle);

/// acos and asin of values a little outside [-1, 1] through rounding (by up to 1e-10) give
/// the boundary angle; farther outside, NaN.
double SafeAcos(double c);
double SafeAsin(double s);

/// The joint map of a closed-form model: model angle = sign * chain angle - offset.
Eigen::Matrix<double, 6, 1> ToModelJoints(const std::array<double, 6>& offsets,
                                          const std::array<double, 6>& signs,
                                          const Eigen::Matrix<double, 6, 1>& q);
/// Its inverse, wrapped to [-pi, pi).
Eigen::Matrix<double, 6, 1> FromModelJoints(const std::array<double, 6>& offsets,
                                            const std::array<double, 6>& signs,
                                            const Eigen::Matrix<double, 6, 1>& t);

/// Unit-direction relations of a chain's axes at q = 0, within `tolerance` [rad].
class AxisRelations {
 public:
  AxisRelations(std::vector<JointAxis> axes, double tolerance)
      : axes_(std::move(axes)), tolerance_(tolerance) {}
  bool Parallel(int i, int j) const;
  bool Perpendicular(int i, int j) const;
  const JointAxis& operator[](int i) const { return axes_[i]; }

 private:
  std::vector<JointAxis> axes_;
  double tolerance_;
};

/// OK for a chain of 6 revolute or continuous joints; else InvalidArgument "<why>".
absl::Status CheckSixRotaryJoints(const SerialChain& chain);

/// OK if fk(q) equals the chain's X_BT on `samples` seeded random configurations inside
/// [-pi, pi] (position [m] and rotation angle [rad] within `tolerance`); else
/// InvalidArgument "<model> and the chain disagree by <e> at q = [...]".
absl::Status CheckFkAgreement(const SerialChain& chain,
                              const std::function<Eigen::Isometry3d(const Eigen::VectorXd&)>& fk,
                              const std::string& model, double tolerance, int samples);

}  // namespace taskseq::kinematics
