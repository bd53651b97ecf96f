#pragma once

/// @file
/// The workspace a job names: what a client creates once and then solves jobs in.
#include "taskseq/v1/planner_service.pb.h"

namespace taskseq::api {

/// The workspace part of a job (robot, obstacles, limits, roadmap, seed, scene), with the
/// robot as given. A job's scene_path must have been read into scene_yaml.
v1::CreateWorkspaceRequest WorkspaceSpecOf(const v1::SolveJob& job);

}  // namespace taskseq::api
