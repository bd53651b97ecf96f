#pragma once

/// @file
/// A serial arm of revolute joints moving in the plane z = 0 of its base frame B.
/// Joint i turns link i about z; the tool T sits at the end of the last link, its x axis
/// along that link. Angles [rad], lengths [m].

#include <vector>

#include <Eigen/Core>
#include "absl/status/statusor.h"

#include "core/kinematics/ik_solutions.h"

namespace taskseq::kinematics {

/// Tool position and heading of a planar arm, in its base frame B.
struct PlanarToolPose {
  Eigen::Vector2d p_BT;  ///< Tool position [m].
  double phi_BT = 0.0;   ///< Heading of the last link [rad], wrapped to [-pi, pi).
};

/// A planar n-link revolute arm. Value type; copyable.
class PlanarArm {
 public:
  /// Validates the link lengths: at least one, each finite and > 0.
  static absl::StatusOr<PlanarArm> Create(std::vector<double> link_lengths);

  /// Number of joints (one per link).
  int dof() const { return static_cast<int>(link_lengths_.size()); }

  /// Link lengths [m], base first.
  const std::vector<double>& link_lengths() const { return link_lengths_; }

  /// Total reach: the sum of the link lengths [m].
  double reach() const;

  /// Forward kinematics: tool pose in B for joint angles q (size dof()).
  PlanarToolPose CalcToolPose(const Eigen::VectorXd& q) const;

  /// Joint positions in B: the base origin, every joint, then the tool (dof() + 1 points).
  std::vector<Eigen::Vector2d> CalcJointPositions(const Eigen::VectorXd& q) const;

  /// 2R IK for the tool position p_BT (arms with dof() == 2): elbow up and down, one
  /// solution on the outer or inner workspace boundary, none outside it.
  IkSolutions SolvePosition(const Eigen::Vector2d& p_BT) const;

  /// 3R IK for tool position and heading (arms with dof() == 3): up to two solutions.
  IkSolutions SolvePose(const Eigen::Vector2d& p_BT, double phi_BT) const;

 private:
  explicit PlanarArm(std::vector<double> link_lengths) : link_lengths_(std::move(link_lengths)) {}
  std::vector<double> link_lengths_;
};

}  // namespace taskseq::kinematics
