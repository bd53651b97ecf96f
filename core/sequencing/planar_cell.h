#pragma once

/// @file
/// A planar revolute arm (2 or 3 links, base at the world origin) among axis-aligned
/// boxes: the seed paper's experiment as a RobotCell. Collisions go through FCL.

#include <memory>
#include <vector>

#include "absl/status/statusor.h"

#include "core/collision/fcl_world.h"
#include "core/collision/planar_scene.h"
#include "core/kinematics/planar_arm.h"
#include "core/sequencing/problem.h"

namespace taskseq::sequencing {

/// The planar cell. Immutable; thread-safe.
class PlanarCell final : public RobotCell {
 public:
  /// `space` gives the joint limits (its dof must match the link count, 2 or 3).
  static absl::StatusOr<std::unique_ptr<PlanarCell>> Create(
      const std::vector<double>& link_lengths, kinematics::JointSpace space,
      std::vector<collision::PlanarBox> boxes);

  const kinematics::JointSpace& joint_space() const override { return space_; }
  /// 2 links: the position. 3 links: position and heading (the yaw of X_WK).
  kinematics::IkSolutions SolveIk(const Task& task) const override;
  geometry::Pose CalcToolPose(const Eigen::VectorXd& q) const override;
  const collision::ConfigurationChecker& checker() const override { return *world_; }

  const kinematics::PlanarArm& arm() const { return arm_; }
  const std::vector<collision::PlanarBox>& boxes() const { return boxes_; }

 private:
  PlanarCell(kinematics::PlanarArm arm, kinematics::JointSpace space,
             std::vector<collision::PlanarBox> boxes, std::unique_ptr<collision::FclWorld> world)
      : arm_(std::move(arm)),
        space_(std::move(space)),
        boxes_(std::move(boxes)),
        world_(std::move(world)) {}
  kinematics::PlanarArm arm_;
  kinematics::JointSpace space_;
  std::vector<collision::PlanarBox> boxes_;
  std::unique_ptr<collision::FclWorld> world_;
};

}  // namespace taskseq::sequencing
