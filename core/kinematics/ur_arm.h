#pragma once

/// @file
/// Universal Robots arms (UR3/5/10/16 and their e-series): 6R with axes 2, 3, 4 parallel
/// and no spherical wrist. Standard DH forward kinematics and all (up to 8) IK solutions in
/// closed form, and the fit of that model to a SerialChain. Lengths [m], angles [rad].

#include <array>

#include <Eigen/Geometry>
#include "absl/status/statusor.h"

#include "core/kinematics/opw_arm.h"
#include "core/kinematics/serial_chain.h"

namespace taskseq::kinematics {

/// The six non-zero DH constants of a UR arm [m] (UR5: 0.089159, -0.425, -0.39225,
/// 0.10915, 0.09465, 0.0823); alpha = (pi/2, 0, 0, pi/2, -pi/2, 0).
struct UrParameters {
  double d1 = 0.0;
  double a2 = 0.0;
  double a3 = 0.0;
  double d4 = 0.0;
  double d5 = 0.0;
  double d6 = 0.0;
};

/// A UR model and how it maps onto a chain: theta = sign * q - offset per joint, the DH
/// base frame O in the chain's base B, and the chain's tool T in the DH flange frame E.
struct UrArm {
  UrParameters params;
  std::array<double, 6> offsets{};                ///< [rad]
  std::array<double, 6> signs{1, 1, 1, 1, 1, 1};  ///< +1 or -1
  Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_ET = Eigen::Isometry3d::Identity();
};

/// X_BT at chain joint values q.
Eigen::Isometry3d CalcUrToolPose(const UrArm& arm, const Eigen::Matrix<double, 6, 1>& q);

/// Every solution reaching X_BT, angles wrapped to [-pi, pi). At a wrist singularity
/// (axes 4 and 6 parallel) one of the continuum is returned, with joint 6 at its model zero.
/// Limits are not applied.
void SolveUrIk(const UrArm& arm, const Eigen::Isometry3d& X_BT, Ik6Solutions& out);

/// Derives the UR model of `chain` from its joint axes at q = 0 and checks its FK against
/// the chain's on random configurations (to `tolerance`). InvalidArgument says what fails.
absl::StatusOr<UrArm> FitUrArm(const SerialChain& chain, double tolerance = 1e-9);

/// Checks that `arm` and `chain` are the same robot (FK on `samples` random configurations).
absl::Status CheckUrMatchesChain(const UrArm& arm, const SerialChain& chain,
                                 double tolerance = 1e-9, int samples = 1000);

}  // namespace taskseq::kinematics
