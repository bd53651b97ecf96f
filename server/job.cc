#include "server/job.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "api/job_files.h"
#include "api/workspace_spec.h"
#include "core/common/status_macros.h"
#include "server/cell_assembly.h"
#include "server/field_conversion.h"
#include "server/robot_loading.h"

namespace taskseq::server {

absl::StatusOr<std::vector<sequencing::Task>> ToTasks(
    const google::protobuf::RepeatedPtrField<v1::Task>& tasks, const std::string& field) {
  if (tasks.size() > kMaxTasks) {
    return absl::ResourceExhaustedError(
        absl::StrCat(field, ": ", tasks.size(), " tasks, at most ", kMaxTasks, " per job"));
  }
  std::vector<sequencing::Task> out;
  out.reserve(tasks.size());
  for (int i = 0; i < tasks.size(); ++i) {
    const auto& t = tasks[i];
    const std::string at = absl::StrCat(field, "[", i, "]");
    // An id is how a client names a task in updates and reads its stop: a made-up one (its
    // index, as before) could collide with a real id "0".
    if (t.id().empty()) return absl::InvalidArgumentError(absl::StrCat(at, ".id: required"));
    if (t.id().size() > kMaxIdBytes) {
      return absl::InvalidArgumentError(
          absl::StrCat(at, ".id: ", t.id().size(), " bytes, at most ", kMaxIdBytes));
    }
    TASKSEQ_ASSIGN_OR_RETURN(geometry::Pose pose, ToPose(t.pose(), at + ".pose"));
    if (t.free_axis_step() < 0 || !std::isfinite(t.free_axis_step()) ||
        (t.free_axis_step() > 0 && t.free_axis_step() < 1e-3)) {
      return absl::InvalidArgumentError(
          absl::StrCat(at, ".free_axis_step: must be 0 or at least 0.001 rad"));
    }
    out.push_back({t.id(), pose, t.position_only(), t.free_axis_step()});
  }
  return out;
}

absl::StatusOr<sequencing::Problem> ToProblem(const v1::SolveJob& job,
                                              const sequencing::RobotCell& cell) {
  if (job.tasks_size() == 0) return absl::InvalidArgumentError("tasks: the job has no tasks");
  sequencing::Problem problem;
  problem.cell = &cell;
  TASKSEQ_ASSIGN_OR_RETURN(problem.tasks, ToTasks(job.tasks(), "tasks"));
  if (job.home_size() > 0) {
    Eigen::VectorXd home(job.home_size());
    for (int i = 0; i < job.home_size(); ++i) home[i] = job.home(i);
    if (home.size() != cell.joint_space().dof()) {
      return absl::InvalidArgumentError(absl::StrCat("home: ", home.size(), " values, the arm has ",
                                                     cell.joint_space().dof(), " joints"));
    }
    problem.q_home = home;
  }
  TASKSEQ_RETURN_IF_ERROR(sequencing::ValidateProblem(problem));
  return problem;
}

std::string JobName(const v1::SolveJob& job) { return job.name().empty() ? "job" : job.name(); }

v1::SolveResult ToProtoResult(const std::string& name, sequencing::Method method,
                              const sequencing::SequencingResult& result) {
  v1::SolveResult out;
  out.set_name(name);
  out.set_method(method == sequencing::Method::kRoboTsp ? v1::METHOD_ROBOTSP : v1::METHOD_TASKSEQ);
  out.set_cost(result.cost);
  const auto put = [](const Eigen::VectorXd& q, v1::JointVector* v) {
    v->mutable_values()->Add(q.data(), q.data() + q.size());
  };
  for (const auto& s : result.stops) {
    v1::TourStop* stop = out.add_stops();
    stop->set_task_id(s.task_id);
    put(s.q, stop->mutable_q());
  }
  for (const auto& leg : result.legs) {
    v1::TourLeg* l = out.add_legs();
    l->set_from(leg.from);
    l->set_to(leg.to);
    l->set_cost(leg.cost);
    l->set_estimated_cost(leg.estimated_cost);
    for (const auto& q : leg.path) put(q, l->add_path());
  }
  for (const auto& u : result.unreachable) {
    v1::UnreachableTask* t = out.add_unreachable();
    t->set_task_id(u.task_id);
    t->set_reason(u.reason);
  }
  for (const auto& t : result.timings) {
    v1::StageTiming* timing = out.add_timings();
    timing->set_stage(t.stage);
    timing->set_seconds(t.seconds);
  }
  const auto& s = result.stats;
  v1::SolveStats* stats = out.mutable_stats();
  stats->set_tasks(s.tasks);
  stats->set_reachable_tasks(s.reachable_tasks);
  stats->set_configurations(s.configurations);
  stats->set_correlated_task_pairs(s.correlated_task_pairs);
  stats->set_configuration_pairs(s.configuration_pairs);
  stats->set_roadmap_nodes(s.roadmap_nodes);
  stats->set_collision_checks(s.collision_checks);
  stats->set_confirmation_rounds(s.confirmation_rounds);
  stats->set_estimated_tour_cost(s.estimated_tour_cost);
  stats->set_estimated_peak_memory_mb(s.estimated_peak_memory_bytes / 1048576.0);
  out.set_revision(1);
  return out;
}

absl::StatusOr<sequencing::SequencingOptions> ToOptions(const v1::SolveOptions& o) {
  sequencing::SequencingOptions out;
  switch (o.method()) {
    case v1::METHOD_UNSPECIFIED:
    case v1::METHOD_TASKSEQ:
      out.method = sequencing::Method::kTaskseq;
      break;
    case v1::METHOD_ROBOTSP:
      out.method = sequencing::Method::kRoboTsp;
      break;
    default:
      return absl::InvalidArgumentError(absl::StrCat("options.method: unknown value ", o.method()));
  }
  const auto in_range = [](double value, double low, double high) {
    return value >= low && value <= high;  // false for NaN
  };
  const auto& corr = o.correlation();
  if (!in_range(corr.k(), 0, kMaxCorrelationK)) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.correlation.k: must be in 0..", kMaxCorrelationK));
  }
  if (corr.k() > 0) out.correlation.k = corr.k();
  if (!in_range(corr.radius(), 0.0, kMaxCorrelationWeight)) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.correlation.radius: must be in 0..", kMaxCorrelationWeight));
  }
  if (!in_range(corr.lambda(), 0.0, kMaxCorrelationWeight)) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.correlation.lambda: must be in 0..", kMaxCorrelationWeight));
  }
  out.correlation.radius = corr.radius();
  out.correlation.lambda = corr.lambda();
  const auto& rm = o.roadmap();
  if (!in_range(rm.nodes(), 0, kMaxRoadmapNodes)) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.roadmap.nodes: must be in 0..", kMaxRoadmapNodes));
  }
  if (rm.nodes() > 0) out.roadmap.sampling.target_count = rm.nodes();
  if (!in_range(rm.connection_factor(), 0.0, kMaxConnectionFactor)) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.roadmap.connection_factor: must be in 0..", kMaxConnectionFactor));
  }
  if (rm.connection_factor() > 0) out.roadmap.connection_factor = rm.connection_factor();
  if (!in_range(rm.max_neighbours(), 0, roadmap::RoadmapOptions::kMaxNeighbours)) {
    return absl::InvalidArgumentError(absl::StrCat("options.roadmap.max_neighbours: must be in 0..",
                                                   roadmap::RoadmapOptions::kMaxNeighbours));
  }
  if (rm.max_neighbours() > 0) out.roadmap.max_neighbours = rm.max_neighbours();
  if (!(o.gtsp_time_limit_s() >= 0)) {
    return absl::InvalidArgumentError("options.gtsp_time_limit_s: must be >= 0");
  }
  if (o.gtsp_time_limit_s() > 0) out.gtsp_time_limit_s = o.gtsp_time_limit_s();
  switch (o.gtsp_mode()) {
    case v1::GTSP_MODE_UNSPECIFIED:
      break;
    case v1::GTSP_MODE_FAST:
      out.gtsp_mode = gtsp::GtspMode::kFast;
      break;
    case v1::GTSP_MODE_THOROUGH:
      out.gtsp_mode = gtsp::GtspMode::kThorough;
      break;
    case v1::GTSP_MODE_DEFAULT:
      out.gtsp_mode = gtsp::GtspMode::kDefault;
      break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("options.gtsp_mode: unknown value ", o.gtsp_mode()));
  }
  if (o.seed() != 0) out.seed = o.seed();
  if (o.resolution() != 0 && !in_range(o.resolution(), kMinResolution, kMaxResolution)) {
    return absl::InvalidArgumentError(absl::StrCat("options.resolution: must be 0 (default) or in ",
                                                   kMinResolution, "..", kMaxResolution, " rad"));
  }
  if (o.resolution() > 0) out.resolution = o.resolution();
  out.smooth = !o.no_smoothing();
  if (!in_range(o.threads(), 0, kMaxThreads)) {
    return absl::InvalidArgumentError(absl::StrCat("options.threads: must be in 0..", kMaxThreads));
  }
  out.num_threads = o.threads();
  return out;
}

absl::StatusOr<LoadedJob> LoadJob(const v1::SolveJob& given, const std::filesystem::path& job_dir) {
  if (given.tasks_size() == 0) return absl::InvalidArgumentError("tasks: the job has no tasks");
  TASKSEQ_ASSIGN_OR_RETURN(std::vector<sequencing::Task> checked, ToTasks(given.tasks(), "tasks"));
  if (!given.workspace_id().empty() || given.robot().has_robot_id()) {
    return absl::InvalidArgumentError(
        "robot: robot_id and workspace_id name models on a server; give the robot here");
  }
  v1::SolveJob job = given;
  TASKSEQ_RETURN_IF_ERROR(api::InlineJobFiles(job, job_dir));
  LoadedJob out;
  out.name = JobName(job);
  std::shared_ptr<const LoadedRobot> robot;
  if (job.robot().has_upload()) {
    // A job file's robot is the user's own: trusted.
    TASKSEQ_ASSIGN_OR_RETURN(robot,
                             LoadRobot(job.robot().upload(), /*read_collada=*/true,
                                       given.robot().has_urdf() ? "robot.urdf" : "robot.upload"));
    out.notes = robot->model.warnings;
    out.notes.push_back(robot->description);
  }
  TASKSEQ_ASSIGN_OR_RETURN(out.cell, BuildCell(api::WorkspaceSpecOf(job), robot.get()));
  out.planar = dynamic_cast<const sequencing::PlanarCell*>(out.cell.get());
  out.world = dynamic_cast<const collision::FclWorld*>(&out.cell->checker());
  TASKSEQ_ASSIGN_OR_RETURN(out.problem, ToProblem(job, *out.cell));
  TASKSEQ_ASSIGN_OR_RETURN(out.options, ToOptions(job.options()));
  return out;
}

}  // namespace taskseq::server
