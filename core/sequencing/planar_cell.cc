#include "core/sequencing/planar_cell.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace taskseq::sequencing {

absl::StatusOr<std::unique_ptr<PlanarCell>> PlanarCell::Create(
    const std::vector<double>& link_lengths, kinematics::JointSpace space,
    std::vector<collision::PlanarBox> boxes) {
  auto arm = kinematics::PlanarArm::Create(link_lengths);
  if (!arm.ok()) return arm.status();
  if (arm->dof() != 2 && arm->dof() != 3) {
    return absl::InvalidArgumentError(
        absl::StrCat("robot.planar.link_lengths: 2 or 3 links are supported, got ", arm->dof()));
  }
  if (space.dof() != arm->dof()) {
    return absl::InvalidArgumentError(
        absl::StrCat("joint_limits: ", space.dof(), " given, the arm has ", arm->dof(), " joints"));
  }
  auto world = collision::MakePlanarFclWorld(link_lengths, space.lower().minCoeff(),
                                             space.upper().maxCoeff(), boxes);
  if (!world.ok()) return world.status();
  return std::unique_ptr<PlanarCell>(
      new PlanarCell(*std::move(arm), std::move(space), std::move(boxes), *std::move(world)));
}

kinematics::IkSolutions PlanarCell::SolveIk(const Task& task) const {
  const Eigen::Vector2d p = task.X_WK.translation().head<2>();
  if (arm_.dof() == 2) return arm_.SolvePosition(p);
  const Eigen::Matrix3d R = task.X_WK.rotation().toRotationMatrix();
  return arm_.SolvePose(p, std::atan2(R(1, 0), R(0, 0)));
}

geometry::Pose PlanarCell::CalcToolPose(const Eigen::VectorXd& q) const {
  const kinematics::PlanarToolPose X = arm_.CalcToolPose(q);
  return geometry::Pose(Eigen::Vector3d(X.p_BT.x(), X.p_BT.y(), 0.0),
                        Eigen::Quaterniond(Eigen::AngleAxisd(X.phi_BT, Eigen::Vector3d::UnitZ())));
}

}  // namespace taskseq::sequencing
