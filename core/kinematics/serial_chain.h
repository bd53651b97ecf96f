#pragma once

/// @file
/// A serial kinematic chain: base link B, then one joint and one link per degree of
/// freedom, then a fixed tool frame T on the last link. Frames: B base, L_i link i
/// (L_0 = B), J_i joint i, T tool centre point. Angles [rad], lengths [m].

#include <string>
#include <vector>

#include <Eigen/Geometry>
#include "absl/status/statusor.h"

#include "core/kinematics/joint_space.h"

namespace taskseq::kinematics {

/// One actuated joint: where it sits on its parent link, how it moves, and its limits.
struct ChainJoint {
  std::string name;
  JointType type = JointType::kRevolute;
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  ///< Joint frame in parent link.
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();       ///< Unit axis in the joint frame.
  double lower = 0.0;                                      ///< [rad] or [m].
  double upper = 0.0;                                      ///< [rad] or [m].

  /// X_JL: the child link in the joint frame at joint value q.
  Eigen::Isometry3d CalcMotion(double q) const;
};

/// A serial chain of revolute, continuous and prismatic joints. Value type; copyable.
class SerialChain {
 public:
  /// Validates the joints (unit, finite axes; valid limits) and the tool frame.
  static absl::StatusOr<SerialChain> Create(std::vector<ChainJoint> joints,
                                            const Eigen::Isometry3d& X_LT);

  /// The planar n-link arm of PlanarArm: z-axis revolute joints, link i along its x axis,
  /// each joint limited to [lower, upper].
  static SerialChain Planar(const std::vector<double>& link_lengths, double lower, double upper);

  /// Number of joints.
  int dof() const { return static_cast<int>(joints_.size()); }

  /// Number of links, base included: dof() + 1.
  int num_links() const { return dof() + 1; }

  /// The joints in chain order.
  const std::vector<ChainJoint>& joints() const { return joints_; }

  /// The tool frame on the last link.
  const Eigen::Isometry3d& X_LT() const { return X_LT_; }

  /// The joint space (types and limits) of this chain.
  const JointSpace& joint_space() const { return space_; }

  /// Fills X_BL[i] with the pose of link i in the base (X_BL[0] is the identity).
  void CalcLinkPoses(const Eigen::VectorXd& q, std::vector<Eigen::Isometry3d>& X_BL) const;

  /// Fills X_WL[i] with the pose of link i in W, the base posed at X_WB: the chain's products
  /// start from X_WB, which saves a product per link over X_WB * X_BL[i].
  void CalcLinkPoses(const Eigen::VectorXd& q, const Eigen::Isometry3d& X_WB,
                     std::vector<Eigen::Isometry3d>& X_WL) const;

  /// X_BT, the tool in the base frame.
  Eigen::Isometry3d CalcToolPose(const Eigen::VectorXd& q) const;

 private:
  // What a joint's products may leave out, found once: an origin without rotation, an axis
  // along a frame axis.
  struct JointStructure {
    bool X_PJ_translation_only = false;
    int frame_axis = -1;  // 0, 1, 2 when axis_J is +-x, +-y, +-z, else -1
  };
  SerialChain(std::vector<ChainJoint> joints, const Eigen::Isometry3d& X_LT, JointSpace space);
  std::vector<ChainJoint> joints_;
  std::vector<JointStructure> structure_;
  Eigen::Isometry3d X_LT_;
  JointSpace space_;
};

}  // namespace taskseq::kinematics
