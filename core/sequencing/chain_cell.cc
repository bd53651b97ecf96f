#include "core/sequencing/chain_cell.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"

namespace taskseq::sequencing {

absl::StatusOr<std::unique_ptr<ChainCell>> ChainCell::Create(
    kinematics::SerialChain chain, const Eigen::Isometry3d& X_WB,
    std::unique_ptr<kinematics::IkSolver> ik, std::unique_ptr<collision::FclWorld> world,
    std::optional<kinematics::JointSpace> space) {
  if (ik == nullptr || world == nullptr) {
    return absl::InvalidArgumentError("cell: an IK solver and a collision world are required");
  }
  if (!X_WB.matrix().allFinite()) return absl::InvalidArgumentError("cell: X_WB is not finite");
  kinematics::JointSpace js = space ? *std::move(space) : chain.joint_space();
  if (js.dof() != chain.dof()) {
    return absl::InvalidArgumentError(
        absl::StrCat("joint_limits: ", js.dof(), " given, the arm has ", chain.dof(), " joints"));
  }
  return std::unique_ptr<ChainCell>(
      new ChainCell(std::move(chain), X_WB, std::move(ik), std::move(world), std::move(js)));
}

kinematics::IkSolutions ChainCell::SolveIk(const Task& task) const {
  kinematics::IkSolutions out;
  if (task.position_only && chain_.dof() >= 6) {
    out.reason = "position-only tasks are for planar arms; give the tool orientation";
    return out;
  }
  const Eigen::Isometry3d X_BK = X_WB_.inverse() * task.X_WK.ToIsometry();
  int turns = 1;
  if (task.free_axis_step > 0) {
    turns = std::max(1, static_cast<int>(std::ceil(2 * std::numbers::pi / task.free_axis_step)));
  }
  std::vector<Eigen::VectorXd> found;
  for (int k = 0; k < turns; ++k) {
    Eigen::Isometry3d X_BT = X_BK;
    X_BT.linear() *= Eigen::AngleAxisd(2 * std::numbers::pi * k / turns, Eigen::Vector3d::UnitZ())
                         .toRotationMatrix();
    ik_->Solve(X_BT, task.position_only, found);
  }
  for (Eigen::VectorXd& q : found) {
    if (!q.allFinite()) continue;
    const bool duplicate = std::any_of(out.solutions.begin(), out.solutions.end(),
                                       [&](const auto& o) { return space_.Distance(q, o) < 1e-6; });
    if (!duplicate) out.solutions.push_back(std::move(q));
  }
  if (out.solutions.empty()) {
    out.reason = absl::StrCat(ik_->description(), " finds none: the pose is out of reach");
  }
  return out;
}

geometry::Pose ChainCell::CalcToolPose(const Eigen::VectorXd& q) const {
  return geometry::Pose::FromIsometry(X_WB_ * chain_.CalcToolPose(q));
}

}  // namespace taskseq::sequencing
