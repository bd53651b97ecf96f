#pragma once

/// @file
/// The joint space of a serial arm: per-joint type and limits, and the torus-aware metric.
/// Limited revolute joints live on an interval cut from the circle, so they are Euclidean;
/// continuous joints wrap, and their distances go the short way round.

#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>
#include "absl/status/statusor.h"

namespace taskseq::kinematics {

/// What a joint does.
enum class JointType {
  kRevolute,    ///< Rotation with limits [rad].
  kContinuous,  ///< Rotation without limits: a circle [rad].
  kPrismatic,   ///< Translation with limits [m].
};

/// One joint's type and limits. Continuous joints ignore lower/upper.
struct JointLimit {
  std::string name;
  JointType type = JointType::kRevolute;
  double lower = 0.0;  ///< [rad] or [m].
  double upper = 0.0;  ///< [rad] or [m].
};

/// Wraps an angle to [-pi, pi).
double WrapToPi(double angle);

/// A joint space: the state space that roadmap, refinement and correlation measure in.
class JointSpace {
 public:
  /// Largest magnitude of a limit [rad or m].
  static constexpr double kMaxJointLimit = 100.0;
  /// Widest revolute range [rad]: 4 turns, 5 copies of a configuration on the joint.
  static constexpr double kMaxRevoluteRange = 8.0 * std::numbers::pi;

  /// Validates the limits: finite, within +-kMaxJointLimit, lower <= upper for limited
  /// joints, a revolute one's range at most kMaxRevoluteRange. Errors name `field`[i] and the
  /// reason, e.g. "joint_limits[1]: lower 2 > upper 1".
  static absl::StatusOr<JointSpace> Create(std::vector<JointLimit> joints,
                                           absl::string_view field = "joint_limits");

  /// All-revolute space with symmetric limits [-limit, limit] on each of `dof` joints.
  static JointSpace Symmetric(int dof, double limit);

  /// Number of joints.
  int dof() const { return static_cast<int>(joints_.size()); }

  /// The joints, in chain order.
  const std::vector<JointLimit>& joints() const { return joints_; }

  /// q_b - q_a, taking the short way round on continuous joints.
  Eigen::VectorXd Difference(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b) const;

  /// Path length of the straight motion q_a -> q_b: Euclidean over limited joints,
  /// wrapped over continuous ones [rad, with metres mixed in for prismatic joints].
  double Distance(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b) const;

  /// Length of the piecewise-straight path through `path` (Distance summed over its
  /// segments) [rad]: the tour cost measure.
  double PathLength(const std::vector<Eigen::VectorXd>& path) const;

  /// The point at fraction t in [0, 1] of the straight motion q_a -> q_b, with
  /// continuous joints wrapped back to [-pi, pi).
  Eigen::VectorXd Interpolate(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b,
                              double t) const;

  /// True if q has dof() finite entries, each limited one within [lower - tol, upper + tol].
  bool Contains(const Eigen::VectorXd& q, double tolerance = 1e-9) const;

  /// Explains why Contains(q) is false ("q[2] = 3.5 is outside [-3.14, 3.14]"), or "".
  std::string WhyOutside(const Eigen::VectorXd& q, double tolerance = 1e-9) const;

  /// Wraps continuous joints to [-pi, pi) and leaves the others alone.
  Eigen::VectorXd Normalize(const Eigen::VectorXd& q) const;

  /// Normalize, in place (no allocation).
  void NormalizeInPlace(Eigen::VectorXd& q) const;

  /// Lower and upper bounds per joint; continuous joints report [-pi, pi).
  Eigen::VectorXd lower() const;
  Eigen::VectorXd upper() const;

 private:
  explicit JointSpace(std::vector<JointLimit> joints) : joints_(std::move(joints)) {}
  std::vector<JointLimit> joints_;
};

}  // namespace taskseq::kinematics
