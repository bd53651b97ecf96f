#pragma once

/// @file
/// Job files and results: the proto SolveJob (JSON mapping) to a core Problem, and a
/// result to RESULT.json. The one place the client translates between proto and core.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/sequencing/pipeline.h"
#include "core/sequencing/planar_cell.h"
#include "taskseq/v1/planner.pb.h"

namespace taskseq::client {

/// Most tasks one job may hold.
inline constexpr int kMaxTasks = 100000;

/// A job ready to solve: it owns the robot cell the problem points to.
struct LoadedJob {
  std::string name;
  std::unique_ptr<sequencing::RobotCell> cell;
  const sequencing::PlanarCell* planar = nullptr;  ///< Set for planar robots.
  sequencing::Problem problem;
  sequencing::SequencingOptions options;
  std::vector<std::string> notes;  ///< What was loaded, and warnings (held joints, ...).
};

/// Parses a job in the protobuf JSON mapping. InvalidArgument, saying where, for malformed
/// JSON and unknown fields.
absl::StatusOr<v1::SolveJob> ParseJobJson(const std::string& json);

/// Reads and parses a job file (NotFound if it cannot be read).
absl::StatusOr<v1::SolveJob> ReadJobFile(const std::string& path);

/// Builds the problem. Errors name the field: "tasks[3].pose.rotation: quaternion norm
/// is 0", "joint_limits: 3 given, the arm has 2 joints". ResourceExhausted beyond kMaxTasks.
/// Relative file paths in the job (URDF, SRDF, scene) resolve against `job_dir`.
absl::StatusOr<LoadedJob> LoadJob(const v1::SolveJob& job,
                                  const std::filesystem::path& job_dir = {});

/// RESULT.json: top-level numeric "cost", "stops", "legs" (each with "path", a list of
/// joint vectors), "unreachable", "timings" and "stats".
std::string ResultToJson(const LoadedJob& job, const sequencing::SequencingResult& result);

}  // namespace taskseq::client
