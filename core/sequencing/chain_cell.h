#pragma once

/// @file
/// A serial arm on a fixed base among obstacles, as a RobotCell: any SerialChain (from a
/// URDF or built in code), its IK solver, and its collision world. Tasks with a free tool
/// axis get IK solutions at every step of the turn about the tool's z axis.

#include <memory>
#include <optional>

#include <Eigen/Geometry>
#include "absl/status/statusor.h"

#include "core/collision/fcl_world.h"
#include "core/kinematics/ik_solver.h"
#include "core/kinematics/serial_chain.h"
#include "core/sequencing/problem.h"

namespace taskseq::sequencing {

/// The cell. Immutable; thread-safe.
class ChainCell final : public RobotCell {
 public:
  /// X_WB places the chain's base in the world. `space`, when given, replaces the chain's
  /// limits (same joints; e.g. narrower limits for this job).
  static absl::StatusOr<std::unique_ptr<ChainCell>> Create(
      kinematics::SerialChain chain, const Eigen::Isometry3d& X_WB,
      std::unique_ptr<kinematics::IkSolver> ik, std::unique_ptr<collision::FclWorld> world,
      std::optional<kinematics::JointSpace> space = std::nullopt);

  const kinematics::JointSpace& joint_space() const override { return space_; }
  kinematics::IkSolutions SolveIk(const Task& task) const override;
  geometry::Pose CalcToolPose(const Eigen::VectorXd& q) const override;
  const collision::ConfigurationChecker& checker() const override { return *world_; }

  const kinematics::SerialChain& chain() const { return chain_; }
  const kinematics::IkSolver& ik() const { return *ik_; }
  const collision::FclWorld& world() const { return *world_; }
  const Eigen::Isometry3d& X_WB() const { return X_WB_; }

 private:
  ChainCell(kinematics::SerialChain chain, const Eigen::Isometry3d& X_WB,
            std::unique_ptr<kinematics::IkSolver> ik, std::unique_ptr<collision::FclWorld> world,
            kinematics::JointSpace space)
      : chain_(std::move(chain)),
        X_WB_(X_WB),
        ik_(std::move(ik)),
        world_(std::move(world)),
        space_(std::move(space)) {}
  kinematics::SerialChain chain_;
  Eigen::Isometry3d X_WB_;
  std::unique_ptr<kinematics::IkSolver> ik_;
  std::unique_ptr<collision::FclWorld> world_;
  kinematics::JointSpace space_;
};

}  // namespace taskseq::sequencing
