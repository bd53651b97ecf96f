#pragma once

/// @file
/// Uploaded robots: a RobotUpload parsed and checked into the model a robot id names, with
/// errors under the fields the client sent.
#include <memory>
#include <string>

#include <Eigen/Geometry>
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

#include "core/kinematics/ik_solver.h"
#include "core/model/urdf_model.h"
#include "taskseq/v1/planner.pb.h"

namespace taskseq::server {

/// A URDF robot, parsed and checked: what a robot id names. Immutable.
struct LoadedRobot {
  model::RobotModel model;                                 ///< Its chain ends at the TCP.
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();  ///< The URDF root in the world.
  kinematics::IkChoice ik;
  std::string description;  ///< Joints, IK family, geometry.
};

/// Parses and checks an uploaded robot (URDF, SRDF, meshes by model-relative path, IK);
/// errors name its fields as sent in `robot_field` (see RobotUploadField). COLLADA
/// collision meshes are read only with `read_collada` (see model::UrdfOptions).
absl::StatusOr<std::shared_ptr<const LoadedRobot>> LoadRobot(const v1::RobotUpload& upload,
                                                             bool read_collada,
                                                             const std::string& robot_field);

}  // namespace taskseq::server
