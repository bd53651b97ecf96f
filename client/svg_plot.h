#pragma once

/// @file
/// SVG plots of a solved job. Planar jobs get the seed paper's Fig. 2: task space
/// (obstacles, reached and unreachable tasks, the arm at each stop, the tour) beside joint
/// space (C-space obstacles, every 2pi copy of every configuration, the tour). Other robots
/// get the tool path in a top view and a side view, with the obstacles' outlines.

#include <filesystem>
#include <string>

#include "absl/status/statusor.h"
#include "taskseq/v1/planner_service.pb.h"

namespace taskseq::client {

/// The SVG document of `result`, solved from `job` (its files relative to `job_dir`). The
/// plot rebuilds the job's cell in this process (a robot's meshes are read again).
absl::StatusOr<std::string> PlotSvg(const v1::SolveJob& job, const std::filesystem::path& job_dir,
                                    const v1::SolveResult& result);

}  // namespace taskseq::client
