#include "client/job.h"

#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <google/protobuf/util/json_util.h>
#include <nlohmann/json.hpp>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/model/moveit_scene.h"
#include "core/model/urdf_model.h"
#include "core/sequencing/chain_cell.h"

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

// The job's joint limits over `base` (the robot's own joints and limits).
absl::StatusOr<kinematics::JointSpace> ToJointSpace(const v1::SolveJob& job,
                                                    const kinematics::JointSpace& base) {
  if (job.joint_limits_size() == 0) return base;
  if (job.joint_limits_size() != base.dof()) {
    return absl::InvalidArgumentError(absl::StrCat("joint_limits: ", job.joint_limits_size(),
                                                   " given, the arm has ", base.dof(), " joints"));
  }
  std::vector<kinematics::JointLimit> limits = base.joints();
  for (int i = 0; i < base.dof(); ++i) {
    if (limits[i].type == kinematics::JointType::kContinuous) continue;
    limits[i].lower = job.joint_limits(i).lower();
    limits[i].upper = job.joint_limits(i).upper();
  }
  return kinematics::JointSpace::Create(std::move(limits), "joint_limits");
}

absl::StatusOr<std::string> ReadText(const std::filesystem::path& path, const std::string& field) {
  std::ifstream in(path);
  if (!in) {
    return absl::NotFoundError(absl::StrCat(field, ": cannot open '", path.string(), "'"));
  }
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::filesystem::path Resolve(const std::filesystem::path& job_dir, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() || job_dir.empty() ? p : job_dir / p;
}

absl::Status Prefixed(const absl::Status& s, absl::string_view prefix) {
  return absl::Status(s.code(), absl::StrCat(prefix, s.message()));
}

absl::StatusOr<collision::Shape> ToShape(const v1::Obstacle& o, const std::string& field) {
  switch (o.shape_case()) {
    case v1::Obstacle::kBox: {
      const auto& s = o.box().size();
      if (!(s.x() > 0 && s.y() > 0 && s.z() > 0) || !std::isfinite(s.x() + s.y() + s.z())) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".box.size: must be > 0"));
      }
      return collision::Shape::Box({s.x(), s.y(), s.z()});
    }
    case v1::Obstacle::kSphere:
      if (!(o.sphere().radius() > 0) || !std::isfinite(o.sphere().radius())) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".sphere.radius: must be > 0"));
      }
      return collision::Shape::Sphere(o.sphere().radius());
    case v1::Obstacle::kCylinder: {
      const auto& c = o.cylinder();
      if (!(c.radius() > 0 && c.length() > 0) || !std::isfinite(c.radius() + c.length())) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".cylinder: radius and length must be > 0"));
      }
      return collision::Shape::Cylinder(c.radius(), c.length());
    }
    default:
      return absl::InvalidArgumentError(
          absl::StrCat(field, ": URDF robots take box, sphere or cylinder obstacles"));
  }
}

template <typename Params>
absl::Status ReadOffsetsAndSigns(const Params& p, const std::string& field,
                                 std::array<double, 6>& offsets, std::array<double, 6>& signs) {
  if (p.offsets_size() != 0 && p.offsets_size() != 6) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".offsets: 6 values or none"));
  }
  if (p.signs_size() != 0 && p.signs_size() != 6) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".signs: 6 values or none"));
  }
  for (int i = 0; i < p.offsets_size(); ++i) offsets[i] = p.offsets(i);
  for (int i = 0; i < p.signs_size(); ++i) {
    if (p.signs(i) != 1.0 && p.signs(i) != -1.0) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".signs[", i, "]: must be 1 or -1"));
    }
    signs[i] = p.signs(i);
  }
  return absl::OkStatus();
}

absl::StatusOr<kinematics::IkChoice> ToIkChoice(const v1::IkOptions& ik) {
  kinematics::IkChoice choice;
  switch (ik.solver()) {
    case v1::IK_SOLVER_OPW:
      choice.family = kinematics::IkFamily::kOpw;
      break;
    case v1::IK_SOLVER_UR:
      choice.family = kinematics::IkFamily::kUr;
      break;
    case v1::IK_SOLVER_NUMERIC:
      choice.family = kinematics::IkFamily::kNumeric;
      break;
    default:
      break;
  }
  choice.free_joint = ik.free_joint();
  if (ik.free_joint_step() < 0 || std::isnan(ik.free_joint_step())) {
    return absl::InvalidArgumentError("robot.urdf.ik.free_joint_step: must be > 0");
  }
  if (ik.free_joint_step() > 0) choice.free_joint_step = ik.free_joint_step();
  if (ik.numeric_starts() < 0 || ik.numeric_starts() > 10000) {
    return absl::InvalidArgumentError("robot.urdf.ik.numeric_starts: must be in 0..10000");
  }
  if (ik.numeric_starts() > 0) choice.numeric.starts = ik.numeric_starts();
  if (ik.has_opw()) {
    const auto& p = ik.opw();
    kinematics::OpwArm arm;
    arm.params = {p.a1(), p.a2(), p.b(), p.c1(), p.c2(), p.c3(), p.c4()};
    TASKSEQ_RETURN_IF_ERROR(ReadOffsetsAndSigns(p, "robot.urdf.ik.opw", arm.offsets, arm.signs));
    choice.opw = arm;
    choice.family = kinematics::IkFamily::kOpw;
  }
  if (ik.has_ur()) {
    const auto& p = ik.ur();
    kinematics::UrArm arm;
    arm.params = {p.d1(), p.a2(), p.a3(), p.d4(), p.d5(), p.d6()};
    TASKSEQ_RETURN_IF_ERROR(ReadOffsetsAndSigns(p, "robot.urdf.ik.ur", arm.offsets, arm.signs));
    choice.ur = arm;
    choice.family = kinematics::IkFamily::kUr;
  }
  return choice;
}

absl::Status LoadPlanarCell(const v1::SolveJob& job, LoadedJob& out) {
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
  if (!job.scene_path().empty()) {
    return absl::InvalidArgumentError("scene_path: planar robots take box2d obstacles only");
  }
  TASKSEQ_ASSIGN_OR_RETURN(
      auto space, ToJointSpace(job, kinematics::JointSpace::Symmetric(
                                        static_cast<int>(lengths.size()), std::numbers::pi)));
  auto cell = sequencing::PlanarCell::Create(lengths, std::move(space), std::move(boxes));
  if (!cell.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        absl::StartsWith(cell.status().message(), "link_lengths") ? "robot.planar." : "",
        cell.status().message()));
  }
  out.planar = cell->get();
  out.cell = *std::move(cell);
  return absl::OkStatus();
}

absl::Status LoadUrdfCell(const v1::SolveJob& job, const std::filesystem::path& job_dir,
                          LoadedJob& out) {
  const v1::UrdfRobot& urdf = job.robot().urdf();
  if (urdf.path().empty()) return absl::InvalidArgumentError("robot.urdf.path: required");
  model::UrdfOptions options{urdf.base_link(), urdf.tip_link(), ""};
  if (!urdf.srdf_path().empty()) {
    auto srdf = ReadText(Resolve(job_dir, urdf.srdf_path()), "robot.urdf.srdf_path");
    if (!srdf.ok()) return srdf.status();
    options.srdf_xml = *std::move(srdf);
  }
  auto model = model::LoadUrdfFile(Resolve(job_dir, urdf.path()), options);
  if (!model.ok()) return Prefixed(model.status(), "robot.urdf: ");
  geometry::Pose root;
  if (urdf.has_root_pose()) {
    TASKSEQ_ASSIGN_OR_RETURN(root, ToPose(urdf.root_pose(), "robot.urdf.root_pose"));
  }
  const Eigen::Isometry3d X_WR = root.ToIsometry();
  std::vector<collision::Obstacle> obstacles;
  for (int i = 0; i < job.obstacles_size(); ++i) {
    const auto& o = job.obstacles(i);
    const std::string field = absl::StrCat("obstacles[", i, "]");
    TASKSEQ_ASSIGN_OR_RETURN(collision::Shape shape, ToShape(o, field));
    TASKSEQ_ASSIGN_OR_RETURN(geometry::Pose pose, ToPose(o.pose(), field + ".pose"));
    obstacles.push_back({o.name().empty() ? field : o.name(), std::move(shape), pose.ToIsometry()});
  }
  if (!job.scene_path().empty()) {
    TASKSEQ_ASSIGN_OR_RETURN(std::string yaml,
                             ReadText(Resolve(job_dir, job.scene_path()), "scene_path"));
    auto scene = model::ParseMoveItScene(yaml);
    if (!scene.ok()) return Prefixed(scene.status(), "scene_path: ");
    for (collision::Obstacle& o : *scene) {
      o.X_WG = X_WR * o.X_WG;  // Scenes are in the URDF's root frame.
      obstacles.push_back(std::move(o));
    }
  }
  if (urdf.has_tcp()) {
    TASKSEQ_ASSIGN_OR_RETURN(geometry::Pose tcp, ToPose(urdf.tcp(), "robot.urdf.tcp"));
    auto chain = kinematics::SerialChain::Create(model->chain.joints(),
                                                 model->chain.X_LT() * tcp.ToIsometry());
    if (!chain.ok()) return Prefixed(chain.status(), "robot.urdf.tcp: ");
    model->chain = *std::move(chain);
  }
  TASKSEQ_ASSIGN_OR_RETURN(kinematics::IkChoice choice, ToIkChoice(urdf.ik()));
  auto ik = kinematics::MakeIkSolver(model->chain, choice);
  if (!ik.ok()) return Prefixed(ik.status(), "robot.urdf.");
  TASKSEQ_ASSIGN_OR_RETURN(kinematics::JointSpace space,
                           ToJointSpace(job, model->chain.joint_space()));
  const Eigen::Isometry3d X_WB = X_WR * model->X_WB;
  collision::FclWorldOptions world_options;
  world_options.disabled_pairs = model->disabled_pairs;
  auto world = collision::FclWorld::Create(model->chain, X_WB, model->geometry,
                                           std::move(obstacles), world_options);
  if (!world.ok()) return world.status();
  out.notes = model->warnings;
  out.notes.push_back(absl::StrCat(
      "robot '", model->name, "': ", model->chain.dof(), " joints, IK: ", (*ik)->description(),
      ", ", (*world)->num_link_geometries(), " link geometries (", model->num_triangles,
      " mesh triangles), ", (*world)->num_obstacles(), " obstacles"));
  auto cell = sequencing::ChainCell::Create(model->chain, X_WB, *std::move(ik), *std::move(world),
                                            std::move(space));
  if (!cell.ok()) return cell.status();
  out.cell = *std::move(cell);
  return absl::OkStatus();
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
    case v1::GTSP_MODE_DEFAULT:
      out.gtsp_mode = gtsp::GtspMode::kDefault;
      break;
    default:
      break;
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

absl::StatusOr<LoadedJob> LoadJob(const v1::SolveJob& job, const std::filesystem::path& job_dir) {
  LoadedJob out;
  out.name = job.name().empty() ? "job" : job.name();
  if (job.tasks_size() == 0) return absl::InvalidArgumentError("tasks: the job has no tasks");
  if (job.tasks_size() > kMaxTasks) {
    return absl::ResourceExhaustedError(
        absl::StrCat("tasks: ", job.tasks_size(), " tasks, at most ", kMaxTasks, " per job"));
  }
  if (job.robot().has_planar()) {
    TASKSEQ_RETURN_IF_ERROR(LoadPlanarCell(job, out));
  } else if (job.robot().has_urdf()) {
    TASKSEQ_RETURN_IF_ERROR(LoadUrdfCell(job, job_dir, out));
  } else {
    return absl::InvalidArgumentError("robot: no robot model (robot.planar or robot.urdf)");
  }
  out.problem.cell = out.cell.get();
  for (int i = 0; i < job.tasks_size(); ++i) {
    const auto& t = job.tasks(i);
    const std::string field = absl::StrCat("tasks[", i, "].pose");
    auto pose = ToPose(t.pose(), field);
    if (!pose.ok()) return pose.status();
    if (t.free_axis_step() < 0 || !std::isfinite(t.free_axis_step()) ||
        (t.free_axis_step() > 0 && t.free_axis_step() < 1e-3)) {
      return absl::InvalidArgumentError(
          absl::StrCat("tasks[", i, "].free_axis_step: must be 0 or at least 0.001 rad"));
    }
    out.problem.tasks.push_back(
        {t.id().empty() ? absl::StrCat(i) : t.id(), *pose, t.position_only(), t.free_axis_step()});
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
