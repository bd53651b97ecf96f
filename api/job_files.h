#pragma once

/// @file
/// A job's files: job JSON parsed, and the files a job names (URDF, SRDF, meshes, scene)
/// read into it, with paths confined to a folder when a server reads them.
#include <cstddef>
#include <filesystem>
#include <string>

#include "absl/status/statusor.h"

#include "taskseq/v1/planner.pb.h"

namespace taskseq::api {

/// Largest URDF, SRDF or scene file a request may name [bytes].
inline constexpr size_t kMaxModelFileBytes = size_t{64} << 20;
/// Largest job file the CLI reads [bytes].
inline constexpr size_t kMaxJobFileBytes = size_t{256} << 20;

/// Reads a UrdfRobot's files into an upload: the URDF, its SRDF and the collision meshes it
/// names, from the URDF's folder. Relative paths resolve against `dir`; with `confine`, a
/// path that leaves `dir` (absolute, "..", a symlink out) is InvalidArgument, never read.
absl::StatusOr<v1::RobotUpload> ReadRobotFiles(const v1::UrdfRobot& urdf,
                                               const std::filesystem::path& dir, bool confine);

/// Parses a job in the protobuf JSON mapping. InvalidArgument, saying where, for malformed
/// JSON and unknown fields.
absl::StatusOr<v1::SolveJob> ParseJobJson(const std::string& json);

/// Reads and parses a job file (NotFound if it cannot be read).
absl::StatusOr<v1::SolveJob> ReadJobFile(const std::string& path);

/// Reads the files a job names (URDF, SRDF, meshes, scene) into the job, relative to
/// `job_dir`, so that it is self-contained: what the CLI sends to a server, and what a
/// server does, with `confine`, for paths inside its model root.
absl::Status InlineJobFiles(v1::SolveJob& job, const std::filesystem::path& job_dir,
                            bool confine = false);

}  // namespace taskseq::api
