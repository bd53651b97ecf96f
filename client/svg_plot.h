#pragma once

/// @file
/// SVG plots of a solved job. Planar jobs get the seed paper's Fig. 2: task space
/// (obstacles, reached and unreachable tasks, the arm at each stop, the tour) beside joint
/// space (C-space obstacles, every 2pi copy of every configuration, the tour). Other robots
/// get the tool path in a top view and a side view, with the obstacles' outlines.

#include <string>

#include "absl/status/statusor.h"
#include "server/job.h"
#include "taskseq/v1/planner_service.pb.h"

namespace taskseq::client {

/// The SVG document of `result`, solved from `job` (as LoadJob builds it in this process).
absl::StatusOr<std::string> PlotSvg(const server::LoadedJob& job, const v1::SolveResult& result);

}  // namespace taskseq::client
