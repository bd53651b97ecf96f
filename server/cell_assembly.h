#pragma once

/// @file
/// Robot cells: a workspace's robot among its obstacles, scene and joint limits, assembled
/// from its spec.
#include <cstddef>
#include <memory>

#include "absl/status/statusor.h"

#include "core/sequencing/problem.h"
#include "server/robot_loading.h"
#include "taskseq/v1/planner_service.pb.h"

namespace taskseq::server {

/// Most obstacles a cell may hold (obstacles and scene_path's objects together).
inline constexpr size_t kMaxObstacles = 10000;
/// A robot cell: the robot (`robot` for URDF robots, null for planar ones) among the spec's
/// obstacles, scene and joint limits.
absl::StatusOr<std::unique_ptr<sequencing::RobotCell>> BuildCell(
    const v1::CreateWorkspaceRequest& spec, const LoadedRobot* robot);

}  // namespace taskseq::server
