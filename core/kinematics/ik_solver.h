#pragma once

/// @file
/// Inverse kinematics of a serial chain, whatever solves it: the OPW or UR closed form when
/// the chain is one, a discretised free joint for 7-DOF arms, or numeric search. The choice
/// is detected from the chain's geometry or forced, and always checked against the chain.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include "absl/status/statusor.h"

#include "core/kinematics/numeric_ik.h"
#include "core/kinematics/opw_arm.h"
#include "core/kinematics/serial_chain.h"
#include "core/kinematics/ur_arm.h"

namespace taskseq::kinematics {

/// Which solver family.
enum class IkFamily {
  kAuto,     ///< OPW, else UR, else numeric; 7-DOF: a free joint, then the same on the six.
  kOpw,      ///< Closed form for ortho-parallel arms with a spherical wrist.
  kUr,       ///< Closed form for Universal Robots arms.
  kNumeric,  ///< Damped least squares from several starts.
};

/// What the job asks for.
struct IkChoice {
  IkFamily family = IkFamily::kAuto;
  /// Forced model parameters (family kOpw or kUr); their FK must match the chain.
  std::optional<OpwArm> opw;
  std::optional<UrArm> ur;
  /// Chains with more than 6 joints: the joint discretised (name; empty: the last one) and
  /// its step [rad].
  std::string free_joint;
  double free_joint_step = 0.2;
  NumericIkOptions numeric;
};

/// An IK solver for one chain. Immutable; thread-safe.
class IkSolver {
 public:
  virtual ~IkSolver() = default;

  /// What solves, for logs and results ("OPW closed form", "UR closed form", ...).
  virtual std::string description() const = 0;

  /// Appends the solutions reaching X_BT (revolute angles wrapped to [-pi, pi); limits
  /// not applied). `position_only` ignores the orientation (numeric solvers only; closed
  /// forms treat the orientation as given).
  virtual void Solve(const Eigen::Isometry3d& X_BT, bool position_only,
                     std::vector<Eigen::VectorXd>& out) const = 0;
};

/// Builds the solver `choice` asks for. InvalidArgument when a forced family does not fit
/// the chain ("ik: not an OPW arm: axes 2 and 3 are not parallel") or the choice is bad.
absl::StatusOr<std::unique_ptr<IkSolver>> MakeIkSolver(const SerialChain& chain,
                                                       const IkChoice& choice);

}  // namespace taskseq::kinematics
