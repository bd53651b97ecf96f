#pragma once

/// @file
/// Jobs: a SolveJob's tasks, home and options to the core's Problem and options, and the
/// core's result back to the API's. Errors name the field ("tasks[3].pose.orientation:
/// quaternion norm is 0"). A whole job loaded in one process: LoadJob.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

#include "core/collision/fcl_world.h"
#include "core/sequencing/pipeline.h"
#include "core/sequencing/planar_cell.h"
#include "taskseq/v1/planner_service.pb.h"

namespace taskseq::server {

/// Most tasks one job may hold.
inline constexpr int kMaxTasks = 100000;

// Bounds on a job's options, checked at the door (proto field in the name's comment).
inline constexpr int kMaxCorrelationK = 10000;         ///< options.correlation.k
inline constexpr double kMaxCorrelationWeight = 1e6;   ///< .radius [m], .lambda [m^2/rad^2]
inline constexpr int kMaxRoadmapNodes = 2000000;       ///< options.roadmap.nodes
inline constexpr double kMaxConnectionFactor = 100.0;  ///< options.roadmap.connection_factor
inline constexpr double kMinResolution = 1e-4;         ///< options.resolution [rad]
inline constexpr double kMaxResolution = 0.1;          ///< options.resolution [rad]
inline constexpr int kMaxThreads = 256;                ///< options.threads
/// Longest task id [bytes] (tasks[i].id, update.add[i].id).
inline constexpr size_t kMaxIdBytes = 256;
/// The job's tasks, checked; `field` prefixes errors ("tasks", "update.add").
absl::StatusOr<std::vector<sequencing::Task>> ToTasks(
    const google::protobuf::RepeatedPtrField<v1::Task>& tasks, const std::string& field);

/// The job's options over the defaults.
absl::StatusOr<sequencing::SequencingOptions> ToOptions(const v1::SolveOptions& options);

/// The problem of `job` (tasks, home, checked against the cell) in `cell`.
absl::StatusOr<sequencing::Problem> ToProblem(const v1::SolveJob& job,
                                              const sequencing::RobotCell& cell);

/// The job's name as results carry it: "job" when it has none.
std::string JobName(const v1::SolveJob& job);

/// The result as the API returns it.
v1::SolveResult ToProtoResult(const std::string& name, sequencing::Method method,
                              const sequencing::SequencingResult& result);

/// A job ready to solve in one process (benchmarks, tests): it owns its robot cell.
struct LoadedJob {
  std::string name;
  std::unique_ptr<sequencing::RobotCell> cell;
  const sequencing::PlanarCell* planar = nullptr;  ///< Set for planar robots.
  /// The cell's collision world: every cell LoadJob builds, planar or not, checks with one.
  const collision::FclWorld* world = nullptr;
  sequencing::Problem problem;
  sequencing::SequencingOptions options;
  std::vector<std::string> notes;  ///< What was loaded, and warnings (held joints, ...).
};

/// Builds the whole job in this process. Relative paths resolve against `job_dir`.
/// ResourceExhausted beyond kMaxTasks; jobs naming ids (robot_id, workspace_id) need a
/// server and are InvalidArgument here.
absl::StatusOr<LoadedJob> LoadJob(const v1::SolveJob& job,
                                  const std::filesystem::path& job_dir = {});

}  // namespace taskseq::server
