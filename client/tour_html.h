#pragma once

/// @file
/// A tour you can watch: one self-contained HTML page (three.js and the data inlined, no
/// network at view time) with the robot's collision geometry, the obstacles and the task poses
/// in 3-D, the arm animated along the tour, and the joint angles over the tour with their limits.

#include <string>

#include "absl/status/statusor.h"
#include "server/job.h"
#include "taskseq/v1/planner_service.pb.h"

namespace taskseq::client {

/// Most animation frames a page holds; longer tours are sampled more coarsely.
inline constexpr int kMaxTourFrames = 12000;

/// Largest joint step between two frames [rad] when the tour fits in kMaxTourFrames.
inline constexpr double kTourFrameStep = 0.02;

/// The page of `result`, solved from `job` (as LoadJob builds it in this process: its cell poses
/// the robot's links along the tour).
absl::StatusOr<std::string> TourHtml(const server::LoadedJob& job, const v1::SolveResult& result);

}  // namespace taskseq::client
