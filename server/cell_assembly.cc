#include "server/cell_assembly.h"

#include <cmath>
#include <numbers>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "api/field_paths.h"
#include "core/common/status_macros.h"
#include "core/model/moveit_scene.h"
#include "core/sequencing/chain_cell.h"
#include "core/sequencing/planar_cell.h"
#include "server/field_conversion.h"

namespace taskseq::server {

namespace {

// The job's joint limits over `base` (the robot's own joints and limits).
absl::StatusOr<kinematics::JointSpace> ToJointSpace(
    const google::protobuf::RepeatedPtrField<v1::JointLimit>& given,
    const kinematics::JointSpace& base) {
  if (given.empty()) return base;
  if (given.size() != base.dof()) {
    return absl::InvalidArgumentError(absl::StrCat("joint_limits: ", given.size(),
                                                   " given, the arm has ", base.dof(), " joints"));
  }
  std::vector<kinematics::JointLimit> limits = base.joints();
  for (int i = 0; i < base.dof(); ++i) {
    if (limits[i].type == kinematics::JointType::kContinuous) continue;
    limits[i].lower = given[i].lower();
    limits[i].upper = given[i].upper();
  }
  return kinematics::JointSpace::Create(std::move(limits), "joint_limits");
}

absl::StatusOr<collision::Shape> ToShape(const v1::Obstacle& o, const std::string& field) {
  switch (o.shape_case()) {
    case v1::Obstacle::kBox: {
      const auto& s = o.box().size();
      if (!(s.x() > 0 && s.y() > 0 && s.z() > 0) || !std::isfinite(s.x() + s.y() + s.z())) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".box.size: must be > 0"));
      }
      return collision::Shape::Box({s.x(), s.y(), s.z()});
    }
    case v1::Obstacle::kSphere:
      if (!(o.sphere().radius() > 0) || !std::isfinite(o.sphere().radius())) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".sphere.radius: must be > 0"));
      }
      return collision::Shape::Sphere(o.sphere().radius());
    case v1::Obstacle::kCylinder: {
      const auto& c = o.cylinder();
      if (!(c.radius() > 0 && c.length() > 0) || !std::isfinite(c.radius() + c.length())) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".cylinder: radius and length must be > 0"));
      }
      return collision::Shape::Cylinder(c.radius(), c.length());
    }
    default:
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": URDF robots take box, sphere or cylinder obstacles"));
  }
}

// Every collision check visits the obstacles: their number bounds its time.
absl::Status CheckObstacleCount(size_t count) {
  if (count <= kMaxObstacles) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("obstacles: ", count, " (with the scene's), at most ", kMaxObstacles));
}

absl::StatusOr<std::unique_ptr<sequencing::RobotCell>> BuildPlanarCell(
    const v1::CreateWorkspaceRequest& spec) {
  const auto& planar = spec.robot().planar();
  std::vector<double> lengths(planar.link_lengths().begin(), planar.link_lengths().end());
  TASKSEQ_RETURN_IF_ERROR(CheckObstacleCount(spec.obstacles_size()));
  std::vector<collision::PlanarBox> boxes;
  for (int i = 0; i < spec.obstacles_size(); ++i) {
    const auto& o = spec.obstacles(i);
    if (!o.has_box2d() || o.box2d().min_size() != 2 || o.box2d().max_size() != 2) {
      return absl::InvalidArgumentError(absl::StrCat(
          "obstacles[", i, "]: planar robots take box2d obstacles with 2-D min and max"));
    }
    boxes.push_back({Eigen::Vector2d(o.box2d().min(0), o.box2d().min(1)),
                     Eigen::Vector2d(o.box2d().max(0), o.box2d().max(1))});
  }
  if (!spec.scene_yaml().empty()) {
    return absl::InvalidArgumentError("scene_path: planar robots take box2d obstacles only");
  }
  TASKSEQ_ASSIGN_OR_RETURN(
      auto space,
      ToJointSpace(spec.joint_limits(), kinematics::JointSpace::Symmetric(
                                            static_cast<int>(lengths.size()), std::numbers::pi)));
  auto cell = sequencing::PlanarCell::Create(lengths, std::move(space), std::move(boxes));
  if (!cell.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        absl::StartsWith(cell.status().message(), "link_lengths") ? "robot.planar." : "",
        cell.status().message()));
  }
  return std::unique_ptr<sequencing::RobotCell>(*std::move(cell));
}

absl::StatusOr<std::unique_ptr<sequencing::RobotCell>> BuildChainCell(
    const v1::CreateWorkspaceRequest& spec, const LoadedRobot& robot) {
  std::vector<collision::Obstacle> obstacles;
  for (int i = 0; i < spec.obstacles_size(); ++i) {
    const auto& o = spec.obstacles(i);
    const std::string field = absl::StrCat("obstacles[", i, "]");
    TASKSEQ_ASSIGN_OR_RETURN(collision::Shape shape, ToShape(o, field));
    TASKSEQ_ASSIGN_OR_RETURN(geometry::Pose pose, ToPose(o.pose(), field + ".pose"));
    obstacles.push_back({o.name().empty() ? field : o.name(), std::move(shape), pose.ToIsometry()});
  }
  if (!spec.scene_yaml().empty()) {
    auto scene = model::ParseMoveItScene(spec.scene_yaml());
    if (!scene.ok()) return api::Prefixed(scene.status(), "scene_path: ");
    for (collision::Obstacle& o : *scene) {
      o.X_WG = robot.X_WR * o.X_WG;  // Scenes are in the URDF's root frame.
      obstacles.push_back(std::move(o));
    }
  }
  TASKSEQ_RETURN_IF_ERROR(CheckObstacleCount(obstacles.size()));
  const model::RobotModel& m = robot.model;
  auto ik = kinematics::MakeIkSolver(m.chain, robot.ik);
  if (!ik.ok()) return api::Prefixed(ik.status(), "robot.");
  TASKSEQ_ASSIGN_OR_RETURN(kinematics::JointSpace space,
                           ToJointSpace(spec.joint_limits(), m.chain.joint_space()));
  const Eigen::Isometry3d X_WB = robot.X_WR * m.X_WB;
  collision::FclWorldOptions world_options;
  world_options.disabled_pairs = m.disabled_pairs;
  auto world =
      collision::FclWorld::Create(m.chain, X_WB, m.geometry, std::move(obstacles), world_options);
  if (!world.ok()) return world.status();
  auto cell = sequencing::ChainCell::Create(m.chain, X_WB, *std::move(ik), *std::move(world),
                                            std::move(space));
  if (!cell.ok()) return cell.status();
  return std::unique_ptr<sequencing::RobotCell>(*std::move(cell));
}

}  // namespace

absl::StatusOr<std::unique_ptr<sequencing::RobotCell>> BuildCell(
    const v1::CreateWorkspaceRequest& spec, const LoadedRobot* robot) {
  if (spec.robot().has_planar()) return BuildPlanarCell(spec);
  if (robot == nullptr) {
    return absl::InvalidArgumentError("robot: no robot model (robot.planar or robot.urdf)");
  }
  return BuildChainCell(spec, *robot);
}

}  // namespace taskseq::server
