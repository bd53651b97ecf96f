#pragma once

/// @file
/// Numeric inverse kinematics for any serial chain: damped least squares from several
/// seeded starts, solutions deduplicated. The fallback where no closed form applies.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "core/kinematics/serial_chain.h"

namespace taskseq::kinematics {

/// How hard the numeric solver tries.
struct NumericIkOptions {
  int starts = 24;           ///< Random starts per target (plus any seeds given).
  int max_iterations = 100;  ///< Per start.
  double tolerance = 1e-10;  ///< Converged when position [m] and rotation [rad] errors are below.
  double duplicate_distance = 1e-4;  ///< Solutions closer than this [rad] are one.
  uint64_t seed = 1;                 ///< Starts derive from it and the target: deterministic.
};

/// Multi-start damped least squares over a chain. Immutable; thread-safe.
class NumericIk {
 public:
  NumericIk(SerialChain chain, NumericIkOptions options);

  /// Appends every distinct solution found for X_BT (angles of revolute joints wrapped to
  /// [-pi, pi); all within the chain's limits). `position_only` ignores the orientation.
  void Solve(const Eigen::Isometry3d& X_BT, bool position_only,
             std::vector<Eigen::VectorXd>& out) const;

  const SerialChain& chain() const { return chain_; }
  const NumericIkOptions& options() const { return options_; }

 private:
  bool Descend(const Eigen::Isometry3d& X_BT, bool position_only, Eigen::VectorXd& q) const;
  SerialChain chain_;
  NumericIkOptions options_;
};

}  // namespace taskseq::kinematics
