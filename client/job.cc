#include "client/job.h"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <google/protobuf/util/json_util.h>
#include <nlohmann/json.hpp>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace taskseq::client {

namespace {

absl::StatusOr<geometry::Pose> ToPose(const v1::Pose& pose, const std::string& field) {
  const auto& p = pose.position();
  if (!pose.has_orientation()) {
    return geometry::Pose::FromQuaternion(p.x(), p.y(), p.z(), 0, 0, 0, 1, field);
  }
  const auto& q = pose.orientation();
  return geometry::Pose::FromQuaternion(p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w(), field);
}

absl::StatusOr<kinematics::JointSpace> ToJointSpace(const v1::SolveJob& job, int dof) {
  if (job.joint_limits_size() == 0) return kinematics::JointSpace::Symmetric(dof, std::numbers::pi);
  if (job.joint_limits_size() != dof) {
    return absl::InvalidArgumentError(absl::StrCat("joint_limits: ", job.joint_limits_size(),
                                                   " given, the arm has ", dof, " joints"));
  }
  std::vector<kinematics::JointLimit> limits;
  for (int i = 0; i < dof; ++i) {
    limits.push_back({absl::StrCat("joint", i + 1), kinematics::JointType::kRevolute,
                      job.joint_limits(i).lower(), job.joint_limits(i).upper()});
  }
  return kinematics::JointSpace::Create(std::move(limits), "joint_limits");
}

absl::Status ApplyOptions(const v1::SolveOptions& o, sequencing::SequencingOptions& out) {
  out.method = o.method() == v1::METHOD_ROBOTSP ? sequencing::Method::kRoboTsp
                                                : sequencing::Method::kTaskseq;
  if (o.correlation().k() < 0) {
    return absl::InvalidArgumentError("options.correlation.k: must be >= 0");
  }
  if (o.correlation().k() > 0) out.correlation.k = o.correlation().k();
  out.correlation.radius = o.correlation().radius();
  out.correlation.lambda = o.correlation().lambda();
  const auto& rm = o.roadmap();
  if (rm.nodes() < 0 || rm.nodes() > 2000000) {
    return absl::InvalidArgumentError("options.roadmap.nodes: must be in 0..2000000");
  }
  if (rm.nodes() > 0) out.roadmap.sampling.target_count = rm.nodes();
  if (rm.connection_factor() < 0 || !std::isfinite(rm.connection_factor())) {
    return absl::InvalidArgumentError("options.roadmap.connection_factor: must be >= 0");
  }
  if (rm.connection_factor() > 0) out.roadmap.connection_factor = rm.connection_factor();
  if (rm.max_neighbours() < 0) {
    return absl::InvalidArgumentError("options.roadmap.max_neighbours: must be >= 0");
  }
  if (rm.max_neighbours() > 0) out.roadmap.max_neighbours = rm.max_neighbours();
  if (o.gtsp_time_limit_s() < 0 || std::isnan(o.gtsp_time_limit_s())) {
    return absl::InvalidArgumentError("options.gtsp_time_limit_s: must be >= 0");
  }
  if (o.gtsp_time_limit_s() > 0) out.gtsp_time_limit_s = o.gtsp_time_limit_s();
  switch (o.gtsp_mode()) {
    case v1::GTSP_MODE_FAST:
      out.gtsp_mode = gtsp::GtspMode::kFast;
      break;
    case v1::GTSP_MODE_THOROUGH:
      out.gtsp_mode = gtsp::GtspMode::kThorough;
      break;
    default:
      out.gtsp_mode = gtsp::GtspMode::kDefault;
  }
  if (o.seed() != 0) out.seed = o.seed();
  if (o.resolution() < 0 || !std::isfinite(o.resolution())) {
    return absl::InvalidArgumentError("options.resolution: must be > 0");
  }
  if (o.resolution() > 0) out.resolution = o.resolution();
  out.smooth = !o.no_smoothing();
  if (o.threads() < 0) return absl::InvalidArgumentError("options.threads: must be >= 0");
  out.num_threads = o.threads();
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<v1::SolveJob> ParseJobJson(const std::string& json) {
  v1::SolveJob job;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &job, options);
  if (!status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("job: ", std::string(status.message())));
  }
  return job;
}

absl::StatusOr<v1::SolveJob> ReadJobFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open the job file"));
  std::stringstream text;
  text << in.rdbuf();
  auto job = ParseJobJson(text.str());
  if (!job.ok())
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", job.status().message()));
  return job;
}

absl::StatusOr<LoadedJob> LoadJob(const v1::SolveJob& job) {
  LoadedJob out;
  out.name = job.name().empty() ? "job" : job.name();
  if (job.tasks_size() == 0) return absl::InvalidArgumentError("tasks: the job has no tasks");
  if (job.tasks_size() > kMaxTasks) {
    return absl::ResourceExhaustedError(
        absl::StrCat("tasks: ", job.tasks_size(), " tasks, at most ", kMaxTasks, " per job"));
  }
  if (!job.robot().has_planar()) {
    return absl::InvalidArgumentError("robot: no robot model (robot.planar is supported)");
  }
  const auto& planar = job.robot().planar();
  std::vector<double> lengths(planar.link_lengths().begin(), planar.link_lengths().end());
  std::vector<collision::PlanarBox> boxes;
  for (int i = 0; i < job.obstacles_size(); ++i) {
    const auto& o = job.obstacles(i);
    if (!o.has_box2d() || o.box2d().min_size() != 2 || o.box2d().max_size() != 2) {
      return absl::InvalidArgumentError(absl::StrCat(
          "obstacles[", i, "]: planar robots take box2d obstacles with 2-D min and max"));
    }
    boxes.push_back({Eigen::Vector2d(o.box2d().min(0), o.box2d().min(1)),
                     Eigen::Vector2d(o.box2d().max(0), o.box2d().max(1))});
  }
  auto space = ToJointSpace(job, static_cast<int>(lengths.size()));
  if (!space.ok()) return space.status();
  auto cell = sequencing::PlanarCell::Create(lengths, *std::move(space), std::move(boxes));
  if (!cell.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        absl::StartsWith(cell.status().message(), "link_lengths") ? "robot.planar." : "",
        cell.status().message()));
  }
  out.planar = cell->get();
  out.cell = *std::move(cell);
  out.problem.cell = out.cell.get();
  for (int i = 0; i < job.tasks_size(); ++i) {
    const auto& t = job.tasks(i);
    const std::string field = absl::StrCat("tasks[", i, "].pose");
    auto pose = ToPose(t.pose(), field);
    if (!pose.ok()) return pose.status();
    out.problem.tasks.push_back(
        {t.id().empty() ? absl::StrCat(i) : t.id(), *pose, t.position_only()});
  }
  if (job.home_size() > 0) {
    Eigen::VectorXd home(job.home_size());
    for (int i = 0; i < job.home_size(); ++i) home[i] = job.home(i);
    if (home.size() != out.cell->joint_space().dof()) {
      return absl::InvalidArgumentError(absl::StrCat("home: ", home.size(), " values, the arm has ",
                                                     out.cell->joint_space().dof(), " joints"));
    }
    out.problem.q_home = home;
  }
  auto status = ApplyOptions(job.options(), out.options);
  if (!status.ok()) return status;
  return out;
}

std::string ResultToJson(const LoadedJob& job, const sequencing::SequencingResult& result) {
  using nlohmann::json;
  const auto vec = [](const Eigen::VectorXd& q) {
    return std::vector<double>(q.data(), q.data() + q.size());
  };
  json j;
  j["name"] = job.name;
  j["method"] = job.options.method == sequencing::Method::kRoboTsp ? "robotsp" : "taskseq";
  j["cost"] = result.cost;
  j["stops"] = json::array();
  for (const auto& s : result.stops)
    j["stops"].push_back({{"task_id", s.task_id}, {"q", vec(s.q)}});
  j["legs"] = json::array();
  for (const auto& leg : result.legs) {
    json path = json::array();
    for (const auto& q : leg.path) path.push_back(vec(q));
    j["legs"].push_back({{"from", leg.from},
                         {"to", leg.to},
                         {"cost", leg.cost},
                         {"estimated_cost", leg.estimated_cost},
                         {"path", path}});
  }
  j["unreachable"] = json::array();
  for (const auto& u : result.unreachable) {
    j["unreachable"].push_back({{"task_id", u.task_id}, {"reason", u.reason}});
  }
  j["timings"] = json::object();
  for (const auto& t : result.timings) j["timings"][t.stage] = t.seconds;
  const auto& s = result.stats;
  j["stats"] = {{"tasks", s.tasks},
                {"reachable_tasks", s.reachable_tasks},
                {"configurations", s.configurations},
                {"correlated_task_pairs", s.correlated_task_pairs},
                {"configuration_pairs", s.configuration_pairs},
                {"roadmap_nodes", s.roadmap_nodes},
                {"collision_checks", s.collision_checks},
                {"confirmation_rounds", s.confirmation_rounds},
                {"estimated_tour_cost", s.estimated_tour_cost}};
  return j.dump(1);
}

}  // namespace taskseq::client
