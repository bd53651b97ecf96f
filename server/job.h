#pragma once

/// @file
/// Jobs: the proto messages (SolveJob, RobotUpload, CreateWorkspaceRequest) to core values,
/// and core results back to proto. The one place that translates between the API and the
/// core. Errors name the field ("tasks[3].pose.orientation: quaternion norm is 0").

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include "absl/status/statusor.h"

#include "core/kinematics/ik_solver.h"
#include "core/model/urdf_model.h"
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
/// Most obstacles a cell may hold (obstacles and scene_path's objects together).
inline constexpr size_t kMaxObstacles = 10000;
/// Longest task id [bytes] (tasks[i].id, update.add[i].id).
inline constexpr size_t kMaxIdBytes = 256;
/// Largest URDF, SRDF or scene file a request may name [bytes].
inline constexpr size_t kMaxModelFileBytes = size_t{64} << 20;
/// Largest job file the CLI reads [bytes].
inline constexpr size_t kMaxJobFileBytes = size_t{256} << 20;

/// A URDF robot, parsed and checked: what a robot id names. Immutable.
struct LoadedRobot {
  model::RobotModel model;                                 ///< Its chain ends at the TCP.
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();  ///< The URDF root in the world.
  kinematics::IkChoice ik;
  std::string description;  ///< Joints, IK family, geometry.
};

/// The path of a RobotUpload's field `name` when the upload came as `robot_field`: "" for
/// UploadRobot's request ("urdf_xml"), "robot.upload" in a job ("robot.upload.urdf_xml"),
/// or "robot.urdf" when it was read from a UrdfRobot's files, whose fields name them
/// ("robot.urdf.path", "robot.urdf.srdf_path", "robot.urdf.tcp").
std::string RobotUploadField(const std::string& robot_field, absl::string_view name);

/// `status` with a leading "robot.upload.<field>" named as RobotUploadField("robot.urdf")
/// does: for a client that read its job's robot.urdf into robot.upload before sending it.
absl::Status AsUrdfRobotError(const absl::Status& status);

/// Parses and checks an uploaded robot (URDF, SRDF, meshes by model-relative path, IK);
/// errors name its fields as sent in `robot_field` (see RobotUploadField). COLLADA
/// collision meshes are read only with `read_collada` (see model::UrdfOptions).
absl::StatusOr<std::shared_ptr<const LoadedRobot>> LoadRobot(const v1::RobotUpload& upload,
                                                             bool read_collada,
                                                             const std::string& robot_field);

/// Reads a UrdfRobot's files into an upload: the URDF, its SRDF and the collision meshes it
/// names, from the URDF's folder. Relative paths resolve against `dir`; with `confine`, a
/// path that leaves `dir` (absolute, "..", a symlink out) is InvalidArgument, never read.
absl::StatusOr<v1::RobotUpload> ReadRobotFiles(const v1::UrdfRobot& urdf,
                                               const std::filesystem::path& dir, bool confine);

/// A robot cell: the robot (`robot` for URDF robots, null for planar ones) among the spec's
/// obstacles, scene and joint limits.
absl::StatusOr<std::unique_ptr<sequencing::RobotCell>> BuildCell(
    const v1::CreateWorkspaceRequest& spec, const LoadedRobot* robot);

/// The workspace part of a job (robot, obstacles, limits, roadmap, seed, scene), with the
/// robot as given. A job's scene_path must have been read into scene_yaml.
v1::CreateWorkspaceRequest WorkspaceSpecOf(const v1::SolveJob& job);

/// The job's tasks, checked; `field` prefixes errors ("tasks", "update.add").
absl::StatusOr<std::vector<sequencing::Task>> ToTasks(
    const google::protobuf::RepeatedPtrField<v1::Task>& tasks, const std::string& field);

/// The job's options over the defaults.
absl::StatusOr<sequencing::SequencingOptions> ToOptions(const v1::SolveOptions& options);

/// The problem of `job` (tasks, home, checked against the cell) in `cell`.
absl::StatusOr<sequencing::Problem> ToProblem(const v1::SolveJob& job,
                                              const sequencing::RobotCell& cell);

/// The result as the API returns it.
v1::SolveResult ToProtoResult(const std::string& name, sequencing::Method method,
                              const sequencing::SequencingResult& result);

/// A job ready to solve in one process (benchmarks, tests): it owns its robot cell.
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

/// Reads the files a job names (URDF, SRDF, meshes, scene) into the job, relative to
/// `job_dir`, so that it is self-contained: what the CLI sends to a server, and what a
/// server does, with `confine`, for paths inside its model root.
absl::Status InlineJobFiles(v1::SolveJob& job, const std::filesystem::path& job_dir,
                            bool confine = false);

/// Builds the whole job in this process. Relative paths resolve against `job_dir`.
/// ResourceExhausted beyond kMaxTasks; jobs naming ids (robot_id, workspace_id) need a
/// server and are InvalidArgument here.
absl::StatusOr<LoadedJob> LoadJob(const v1::SolveJob& job,
                                  const std::filesystem::path& job_dir = {});

}  // namespace taskseq::server
