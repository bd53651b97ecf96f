#pragma once

/// @file
/// What an inverse-kinematics solver returns: all solutions, or none and why.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace taskseq::kinematics {

/// All IK solutions of one target. Unreachability is data, not an error: `solutions` is
/// empty and `reason` says why ("target 4.5 m from the base is beyond reach 4 m").
struct IkSolutions {
  std::vector<Eigen::VectorXd> solutions;  ///< Joint vectors, angles wrapped to [-pi, pi).
  std::string reason;                      ///< Why there is none; empty when some exist.

  /// True when at least one solution exists.
  bool reachable() const { return !solutions.empty(); }
};

}  // namespace taskseq::kinematics
