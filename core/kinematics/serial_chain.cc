#include "core/kinematics/serial_chain.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace taskseq::kinematics {

Eigen::Isometry3d ChainJoint::CalcMotion(double q) const {
  Eigen::Isometry3d X_JL = Eigen::Isometry3d::Identity();
  if (type == JointType::kPrismatic) {
    X_JL.translation() = q * axis_J;
  } else {
    X_JL.linear() = Eigen::AngleAxisd(q, axis_J).toRotationMatrix();
  }
  return X_JL;
}

namespace {

// R * Rk, Rk the rotation by q about frame axis k (its sign `sign`, +-1) as
// Eigen::AngleAxisd(q, +-e_k).toRotationMatrix() makes it: R's columns i and j (the other two
// axes in cyclic order) turn by q, column k is scaled by that matrix's diagonal entry
// (1 - cos q) + cos q. The same values as the full product, whose other terms are products
// with exact zeros, for a third of its work.
Eigen::Matrix3d RotatedAboutFrameAxis(const Eigen::Matrix3d& R, int k, double sign, double q) {
  const double c = std::cos(q);
  const double s = sign * std::sin(q);
  const int i = (k + 1) % 3;
  const int j = (k + 2) % 3;
  Eigen::Matrix3d out;
  out.col(i) = R.col(i) * c + R.col(j) * s;
  out.col(j) = R.col(i) * (-s) + R.col(j) * c;
  out.col(k) = R.col(k) * ((1.0 - c) + c);
  return out;
}

}  // namespace

SerialChain::SerialChain(std::vector<ChainJoint> joints, const Eigen::Isometry3d& X_LT,
                         JointSpace space)
    : joints_(std::move(joints)), X_LT_(X_LT), space_(std::move(space)) {
  for (const ChainJoint& j : joints_) {
    JointStructure& s = structure_.emplace_back();
    s.X_PJ_translation_only = j.X_PJ.linear() == Eigen::Matrix3d::Identity();
    for (int k = 0; k < 3; ++k) {
      if (std::abs(j.axis_J[k]) == 1.0 && j.axis_J[(k + 1) % 3] == 0.0 &&
          j.axis_J[(k + 2) % 3] == 0.0) {
        s.frame_axis = k;
      }
    }
  }
}

absl::StatusOr<SerialChain> SerialChain::Create(std::vector<ChainJoint> joints,
                                                const Eigen::Isometry3d& X_LT) {
  std::vector<JointLimit> limits;
  for (size_t i = 0; i < joints.size(); ++i) {
    ChainJoint& j = joints[i];
    const double norm = j.axis_J.norm();
    if (!j.axis_J.allFinite() || norm < 1e-9) {
      return absl::InvalidArgumentError(
          absl::StrCat("joints[", i, "] (", j.name, "): axis must be finite and non-zero"));
    }
    j.axis_J /= norm;
    if (!j.X_PJ.matrix().allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat("joints[", i, "] (", j.name, "): origin is not finite"));
    }
    limits.push_back({j.name, j.type, j.lower, j.upper});
  }
  if (!X_LT.matrix().allFinite()) return absl::InvalidArgumentError("tool frame is not finite");
  auto space = JointSpace::Create(std::move(limits), "joints");
  if (!space.ok()) return space.status();
  return SerialChain(std::move(joints), X_LT, *std::move(space));
}

SerialChain SerialChain::Planar(const std::vector<double>& link_lengths, double lower,
                                double upper) {
  std::vector<ChainJoint> joints;
  for (size_t i = 0; i < link_lengths.size(); ++i) {
    ChainJoint j;
    j.name = absl::StrCat("joint", i + 1);
    j.X_PJ = Eigen::Isometry3d::Identity();
    if (i > 0) j.X_PJ.translation() = Eigen::Vector3d(link_lengths[i - 1], 0, 0);
    j.lower = lower;
    j.upper = upper;
    joints.push_back(j);
  }
  Eigen::Isometry3d X_LT = Eigen::Isometry3d::Identity();
  X_LT.translation() = Eigen::Vector3d(link_lengths.back(), 0, 0);
  auto chain = Create(std::move(joints), X_LT);
  TASKSEQ_DEMAND(chain.ok());
  return *std::move(chain);
}

void SerialChain::CalcLinkPoses(const Eigen::VectorXd& q,
                                std::vector<Eigen::Isometry3d>& X_BL) const {
  CalcLinkPoses(q, Eigen::Isometry3d::Identity(), X_BL);
}

void SerialChain::CalcLinkPoses(const Eigen::VectorXd& q, const Eigen::Isometry3d& X_WB,
                                std::vector<Eigen::Isometry3d>& X_WL) const {
  TASKSEQ_DEMAND(q.size() == dof());
  X_WL.resize(num_links());
  X_WL[0] = X_WB;
  for (int i = 0; i < dof(); ++i) {
    const ChainJoint& j = joints_[i];
    const JointStructure& structure = structure_[i];
    // X_WJ X_JL with X_JL's zero translation (revolute) or identity rotation (prismatic)
    // left out of the product, and X_PJ's identity rotation: the same values as the full
    // products, for half their work.
    Eigen::Isometry3d X_WJ;
    if (structure.X_PJ_translation_only) {
      X_WJ.linear() = X_WL[i].linear();
      X_WJ.translation() = X_WL[i].linear() * j.X_PJ.translation() + X_WL[i].translation();
    } else {
      X_WJ = X_WL[i] * j.X_PJ;
    }
    Eigen::Isometry3d& X = X_WL[i + 1];
    if (j.type == JointType::kPrismatic) {
      X.linear() = X_WJ.linear();
      X.translation() = X_WJ.linear() * (q[i] * j.axis_J) + X_WJ.translation();
    } else if (structure.frame_axis >= 0) {
      const int k = structure.frame_axis;
      X.linear() = RotatedAboutFrameAxis(X_WJ.linear(), k, j.axis_J[k], q[i]);
      X.translation() = X_WJ.translation();
    } else {
      X.linear() = X_WJ.linear() * Eigen::AngleAxisd(q[i], j.axis_J).toRotationMatrix();
      X.translation() = X_WJ.translation();
    }
    X.makeAffine();
  }
}

Eigen::Isometry3d SerialChain::CalcToolPose(const Eigen::VectorXd& q) const {
  std::vector<Eigen::Isometry3d> X_BL;
  CalcLinkPoses(q, X_BL);
  return X_BL.back() * X_LT_;
}

}  // namespace taskseq::kinematics
