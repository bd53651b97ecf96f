#pragma once

/// @file
/// Ortho-parallel 6R arms with a spherical wrist (KUKA, ABB, Fanuc, Staubli), in the
/// convention of Brandstotter, Angerer and Hofbaur (2014): frame O at the base on axis 1,
/// zero pose pointing straight up. Forward kinematics and all (up to 8) IK solutions in
/// closed form, and the fit of that model to a SerialChain. Lengths [m], angles [rad].

#include <array>
#include <vector>

#include <Eigen/Geometry>
#include "absl/status/statusor.h"

#include "core/kinematics/serial_chain.h"

namespace taskseq::kinematics {

/// The seven OPW lengths [m].
struct OpwParameters {
  double a1 = 0.0;  ///< Axis 2 ahead of axis 1.
  double a2 = 0.0;  ///< Axis 4 offset from axis 3, perpendicular to the forearm.
  double b = 0.0;   ///< Lateral offset of the arm plane.
  double c1 = 0.0;  ///< Axis 2 above the base.
  double c2 = 0.0;  ///< Upper arm: axis 2 to axis 3.
  double c3 = 0.0;  ///< Forearm: axis 3 to the wrist centre.
  double c4 = 0.0;  ///< Wrist centre to the flange.
};

/// An OPW model and how it maps onto a chain: q_opw = sign * q - offset per joint, the
/// model's base O in the chain's base B, and the chain's tool T in the model's flange E.
struct OpwArm {
  OpwParameters params;
  std::array<double, 6> offsets{};                ///< [rad]
  std::array<double, 6> signs{1, 1, 1, 1, 1, 1};  ///< +1 or -1
  Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_ET = Eigen::Isometry3d::Identity();
};

/// Up to 8 joint vectors in chain convention.
using Ik6Solutions = std::vector<Eigen::Matrix<double, 6, 1>>;

/// X_BT at chain joint values q.
Eigen::Isometry3d CalcOpwToolPose(const OpwArm& arm, const Eigen::Matrix<double, 6, 1>& q);

/// Every solution reaching X_BT, angles wrapped to [-pi, pi). At a wrist singularity
/// (axes 4 and 6 aligned) one of the continuum is returned, with joint 4 at its offset.
/// Limits are not applied.
void SolveOpwIk(const OpwArm& arm, const Eigen::Isometry3d& X_BT, Ik6Solutions& out);

/// Derives the OPW model of `chain` from its joint axes at q = 0, then checks the model's
/// FK against the chain's on random configurations (to `tolerance` [m] and [rad]).
/// InvalidArgument says which property fails ("axes 2 and 3 are not parallel").
absl::StatusOr<OpwArm> FitOpwArm(const SerialChain& chain, double tolerance = 1e-9);

/// Checks that `arm` and `chain` are the same robot: FK agrees on `samples` random
/// configurations within `tolerance`. InvalidArgument gives the worst disagreement.
absl::Status CheckOpwMatchesChain(const OpwArm& arm, const SerialChain& chain,
                                  double tolerance = 1e-9, int samples = 1000);

}  // namespace taskseq::kinematics
