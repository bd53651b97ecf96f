#include "server/job.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <google/protobuf/util/json_util.h>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/common/read_file.h"
#include "core/common/status_macros.h"
#include "core/model/mesh_source.h"
#include "core/model/moveit_scene.h"
#include "core/sequencing/chain_cell.h"

namespace taskseq::server {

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
absl::StatusOr<kinematics::JointSpace> ToJointSpace(
    const google::protobuf::RepeatedPtrField<v1::JointLimit>& given,
    const kinematics::JointSpace& base) {
  if (given.empty()) return base;
  if (given.size() != base.dof()) {
    return absl::InvalidArgumentError(absl::StrCat("joint_limits: ", given.size(),
                                                   " given, the arm has ", base.dof(), " joints"));
  }
  std::vector<kinematics::JointLimit> limits = base.joints();
  for (int i = 0; i < base.dof(); ++i) {
    if (limits[i].type == kinematics::JointType::kContinuous) continue;
    limits[i].lower = given[i].lower();
    limits[i].upper = given[i].upper();
  }
  return kinematics::JointSpace::Create(std::move(limits), "joint_limits");
}

// At most kMaxEchoBytes of `text`, for an error message (gRPC caps the status's size).
std::string Echo(absl::string_view text) {
  constexpr size_t kMaxEchoBytes = 200;
  if (text.size() <= kMaxEchoBytes) return std::string(text);
  return absl::StrCat(text.substr(0, kMaxEchoBytes), "... (", text.size(), " bytes)");
}

// The file a request's `field` named as `given`, found at `path`; errors show `given`, not
// where the server keeps its files.
absl::StatusOr<std::string> ReadText(const std::filesystem::path& path, const std::string& given,
                                     const std::string& field) {
  return common::ReadRegularFile(path, kMaxModelFileBytes,
                                 absl::StrCat(field, " '", Echo(given), "'"));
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

absl::StatusOr<kinematics::IkChoice> ToIkChoice(const v1::IkOptions& ik, const std::string& field) {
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
    case v1::IK_SOLVER_UNSPECIFIED:
      break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".solver: unknown value ", ik.solver()));
  }
  choice.free_joint = ik.free_joint();
  if (ik.free_joint_step() < 0 || std::isnan(ik.free_joint_step())) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".free_joint_step: must be > 0"));
  }
  if (ik.free_joint_step() > 0) choice.free_joint_step = ik.free_joint_step();
  if (ik.numeric_starts() < 0 || ik.numeric_starts() > 10000) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".numeric_starts: must be in 0..10000"));
  }
  if (ik.numeric_starts() > 0) choice.numeric.starts = ik.numeric_starts();
  if (ik.has_opw()) {
    const auto& p = ik.opw();
    kinematics::OpwArm arm;
    arm.params = {p.a1(), p.a2(), p.b(), p.c1(), p.c2(), p.c3(), p.c4()};
    TASKSEQ_RETURN_IF_ERROR(ReadOffsetsAndSigns(p, field + ".opw", arm.offsets, arm.signs));
    choice.opw = arm;
    choice.family = kinematics::IkFamily::kOpw;
  }
  if (ik.has_ur()) {
    const auto& p = ik.ur();
    kinematics::UrArm arm;
    arm.params = {p.d1(), p.a2(), p.a3(), p.d4(), p.d5(), p.d6()};
    TASKSEQ_RETURN_IF_ERROR(ReadOffsetsAndSigns(p, field + ".ur", arm.offsets, arm.signs));
    choice.ur = arm;
    choice.family = kinematics::IkFamily::kUr;
  }
  return choice;
}

// `path` relative to `dir`; with `confine`, only inside it (lexically and after symlinks).
absl::StatusOr<std::filesystem::path> ResolvePath(const std::filesystem::path& dir,
                                                  const std::string& path, bool confine,
                                                  const std::string& field) {
  if (path.find('\0') != std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": the path holds a NUL byte"));
  }
  if (!confine) return Resolve(dir, path);
  auto candidates = model::CandidateModelPaths(path);
  if (!candidates.ok() || candidates->empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": '", Echo(path), "' is outside the model root"));
  }
  std::error_code ec;
  const std::filesystem::path root = std::filesystem::weakly_canonical(dir, ec);
  const std::filesystem::path full =
      std::filesystem::weakly_canonical(root / candidates->front(), ec);
  const auto [end, unused] = std::mismatch(root.begin(), root.end(), full.begin(), full.end());
  if (ec || end != root.end()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": '", Echo(path), "' is outside the model root"));
  }
  return full;
}

// Every collision check visits the obstacles: their number bounds its time.
absl::Status CheckObstacleCount(size_t count) {
  if (count <= kMaxObstacles) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("obstacles: ", count, " (with the scene's), at most ", kMaxObstacles));
}

absl::StatusOr<std::unique_ptr<sequencing::RobotCell>> BuildPlanarCell(
    const v1::CreateWorkspaceRequest& spec) {
  const auto& planar = spec.robot().planar();
  std::vector<double> lengths(planar.link_lengths().begin(), planar.link_lengths().end());
  TASKSEQ_RETURN_IF_ERROR(CheckObstacleCount(spec.obstacles_size()));
  std::vector<collision::PlanarBox> boxes;
  for (int i = 0; i < spec.obstacles_size(); ++i) {
    const auto& o = spec.obstacles(i);
    if (!o.has_box2d() || o.box2d().min_size() != 2 || o.box2d().max_size() != 2) {
      return absl::InvalidArgumentError(absl::StrCat(
          "obstacles[", i, "]: planar robots take box2d obstacles with 2-D min and max"));
    }
    boxes.push_back({Eigen::Vector2d(o.box2d().min(0), o.box2d().min(1)),
                     Eigen::Vector2d(o.box2d().max(0), o.box2d().max(1))});
  }
  if (!spec.scene_yaml().empty()) {
    return absl::InvalidArgumentError("scene_path: planar robots take box2d obstacles only");
  }
  TASKSEQ_ASSIGN_OR_RETURN(
      auto space,
      ToJointSpace(spec.joint_limits(), kinematics::JointSpace::Symmetric(
                                            static_cast<int>(lengths.size()), std::numbers::pi)));
  auto cell = sequencing::PlanarCell::Create(lengths, std::move(space), std::move(boxes));
  if (!cell.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(
        absl::StartsWith(cell.status().message(), "link_lengths") ? "robot.planar." : "",
        cell.status().message()));
  }
  return std::unique_ptr<sequencing::RobotCell>(*std::move(cell));
}

absl::StatusOr<std::unique_ptr<sequencing::RobotCell>> BuildChainCell(
    const v1::CreateWorkspaceRequest& spec, const LoadedRobot& robot) {
  std::vector<collision::Obstacle> obstacles;
  for (int i = 0; i < spec.obstacles_size(); ++i) {
    const auto& o = spec.obstacles(i);
    const std::string field = absl::StrCat("obstacles[", i, "]");
    TASKSEQ_ASSIGN_OR_RETURN(collision::Shape shape, ToShape(o, field));
    TASKSEQ_ASSIGN_OR_RETURN(geometry::Pose pose, ToPose(o.pose(), field + ".pose"));
    obstacles.push_back({o.name().empty() ? field : o.name(), std::move(shape), pose.ToIsometry()});
  }
  if (!spec.scene_yaml().empty()) {
    auto scene = model::ParseMoveItScene(spec.scene_yaml());
    if (!scene.ok()) return Prefixed(scene.status(), "scene_path: ");
    for (collision::Obstacle& o : *scene) {
      o.X_WG = robot.X_WR * o.X_WG;  // Scenes are in the URDF's root frame.
      obstacles.push_back(std::move(o));
    }
  }
  TASKSEQ_RETURN_IF_ERROR(CheckObstacleCount(obstacles.size()));
  const model::RobotModel& m = robot.model;
  auto ik = kinematics::MakeIkSolver(m.chain, robot.ik);
  if (!ik.ok()) return Prefixed(ik.status(), "robot.");
  TASKSEQ_ASSIGN_OR_RETURN(kinematics::JointSpace space,
                           ToJointSpace(spec.joint_limits(), m.chain.joint_space()));
  const Eigen::Isometry3d X_WB = robot.X_WR * m.X_WB;
  collision::FclWorldOptions world_options;
  world_options.disabled_pairs = m.disabled_pairs;
  auto world =
      collision::FclWorld::Create(m.chain, X_WB, m.geometry, std::move(obstacles), world_options);
  if (!world.ok()) return world.status();
  auto cell = sequencing::ChainCell::Create(m.chain, X_WB, *std::move(ik), *std::move(world),
                                            std::move(space));
  if (!cell.ok()) return cell.status();
  return std::unique_ptr<sequencing::RobotCell>(*std::move(cell));
}

}  // namespace

std::string RobotUploadField(const std::string& robot_field, absl::string_view name) {
  if (robot_field == "robot.urdf") {
    // Read from the UrdfRobot's files: name them as it does.
    if (name == "urdf_xml" || name == "meshes") return "robot.urdf.path";
    if (name == "srdf_xml") return "robot.urdf.srdf_path";
  }
  if (robot_field.empty()) return std::string(name);
  return absl::StrCat(robot_field, ".", name);
}

absl::Status AsUrdfRobotError(const absl::Status& status) {
  constexpr absl::string_view kUpload = "robot.upload.";
  const absl::string_view message = status.message();
  if (!absl::StartsWith(message, kUpload)) return status;
  const size_t end = message.find_first_of(".:[", kUpload.size());
  const absl::string_view name = message.substr(kUpload.size(), end - kUpload.size());
  return absl::Status(status.code(),
                      absl::StrCat(RobotUploadField("robot.urdf", name),
                                   end == absl::string_view::npos ? "" : message.substr(end)));
}

absl::StatusOr<std::shared_ptr<const LoadedRobot>> LoadRobot(const v1::RobotUpload& upload,
                                                             bool read_collada,
                                                             const std::string& robot_field) {
  const auto field = [&](absl::string_view name) { return RobotUploadField(robot_field, name); };
  if (upload.urdf_xml().empty()) {
    return absl::InvalidArgumentError(absl::StrCat(field("urdf_xml"), ": required"));
  }
  const model::UrdfOptions options{upload.base_link(), upload.tip_link(), upload.srdf_xml(),
                                   read_collada};
  const model::InMemoryMeshSource meshes(
      std::map<std::string, std::string>(upload.meshes().begin(), upload.meshes().end()));
  auto loaded = model::LoadUrdf(upload.urdf_xml(), meshes, options);
  if (!loaded.ok()) {
    // The loader's message says what it read ("srdf: ...", "mesh '...': ..."): the field.
    const absl::string_view message = loaded.status().message();
    const char* name = absl::StartsWith(message, "srdf")   ? "srdf_xml"
                       : absl::StartsWith(message, "mesh") ? "meshes"
                                                           : "urdf_xml";
    // A mesh the upload lacks is a wrong request, not a missing resource.
    const absl::StatusCode code = loaded.status().code() == absl::StatusCode::kNotFound
                                      ? absl::StatusCode::kInvalidArgument
                                      : loaded.status().code();
    return absl::Status(code, absl::StrCat(field(name), ": ", message));
  }
  auto robot = std::make_shared<LoadedRobot>(
      LoadedRobot{*std::move(loaded), Eigen::Isometry3d::Identity(), {}, {}});
  model::RobotModel& m = robot->model;
  if (upload.has_root_pose()) {
    TASKSEQ_ASSIGN_OR_RETURN(geometry::Pose root, ToPose(upload.root_pose(), field("root_pose")));
    robot->X_WR = root.ToIsometry();
  }
  if (upload.has_tcp()) {
    TASKSEQ_ASSIGN_OR_RETURN(geometry::Pose tcp, ToPose(upload.tcp(), field("tcp")));
    auto chain =
        kinematics::SerialChain::Create(m.chain.joints(), m.chain.X_LT() * tcp.ToIsometry());
    if (!chain.ok()) return Prefixed(chain.status(), field("tcp") + ": ");
    m.chain = *std::move(chain);
  }
  TASKSEQ_ASSIGN_OR_RETURN(robot->ik, ToIkChoice(upload.ik(), field("ik")));
  auto ik = kinematics::MakeIkSolver(m.chain, robot->ik);
  // The solver's message starts "ik: ...".
  if (!ik.ok()) return Prefixed(ik.status(), robot_field.empty() ? "" : robot_field + ".");
  robot->description = absl::StrCat("robot '", m.name, "': ", m.chain.dof(),
                                    " joints, IK: ", (*ik)->description(), ", ", m.geometry.size(),
                                    " link geometries (", m.num_triangles, " mesh triangles)");
  return std::shared_ptr<const LoadedRobot>(std::move(robot));
}

absl::StatusOr<v1::RobotUpload> ReadRobotFiles(const v1::UrdfRobot& urdf,
                                               const std::filesystem::path& dir, bool confine) {
  if (urdf.path().empty()) return absl::InvalidArgumentError("robot.urdf.path: required");
  v1::RobotUpload upload;
  TASKSEQ_ASSIGN_OR_RETURN(const std::filesystem::path urdf_path,
                           ResolvePath(dir, urdf.path(), confine, "robot.urdf.path"));
  auto xml = ReadText(urdf_path, urdf.path(), "robot.urdf.path");
  if (!xml.ok()) return xml.status();
  upload.set_urdf_xml(*std::move(xml));
  if (!urdf.srdf_path().empty()) {
    TASKSEQ_ASSIGN_OR_RETURN(const std::filesystem::path srdf_path,
                             ResolvePath(dir, urdf.srdf_path(), confine, "robot.urdf.srdf_path"));
    TASKSEQ_ASSIGN_OR_RETURN(*upload.mutable_srdf_xml(),
                             ReadText(srdf_path, urdf.srdf_path(), "robot.urdf.srdf_path"));
  }
  auto uris = model::CollisionMeshUris(upload.urdf_xml());
  if (!uris.ok()) return Prefixed(uris.status(), "robot.urdf.path: ");
  const std::filesystem::path model_root =
      urdf_path.parent_path().empty() ? std::filesystem::path(".") : urdf_path.parent_path();
  const model::DirectoryMeshSource meshes(model_root);
  for (const std::string& uri : *uris) {
    auto file = meshes.Read(uri);
    // A missing mesh is left out: loading reports it with the link that names it.
    if (file.ok()) (*upload.mutable_meshes())[file->key] = std::move(file->bytes);
    if (!file.ok() && file.status().code() != absl::StatusCode::kNotFound) {
      return Prefixed(file.status(), "robot.urdf.path: ");
    }
  }
  upload.set_base_link(urdf.base_link());
  upload.set_tip_link(urdf.tip_link());
  *upload.mutable_ik() = urdf.ik();
  if (urdf.has_root_pose()) *upload.mutable_root_pose() = urdf.root_pose();
  if (urdf.has_tcp()) *upload.mutable_tcp() = urdf.tcp();
  return upload;
}

absl::StatusOr<std::unique_ptr<sequencing::RobotCell>> BuildCell(
    const v1::CreateWorkspaceRequest& spec, const LoadedRobot* robot) {
  if (spec.robot().has_planar()) return BuildPlanarCell(spec);
  if (robot == nullptr) {
    return absl::InvalidArgumentError("robot: no robot model (robot.planar or robot.urdf)");
  }
  return BuildChainCell(spec, *robot);
}

v1::CreateWorkspaceRequest WorkspaceSpecOf(const v1::SolveJob& job) {
  v1::CreateWorkspaceRequest spec;
  *spec.mutable_robot() = job.robot();
  *spec.mutable_obstacles() = job.obstacles();
  *spec.mutable_joint_limits() = job.joint_limits();
  *spec.mutable_roadmap() = job.options().roadmap();
  spec.set_seed(job.options().seed());
  spec.set_scene_yaml(job.scene_yaml());
  return spec;
}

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

absl::StatusOr<v1::SolveJob> ParseJobJson(const std::string& json) {
  v1::SolveJob job;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &job, options);
  if (!status.ok()) {
    // protobuf's message can span lines (a caret under the column): one line is the rule.
    std::string message(status.message());
    std::replace(message.begin(), message.end(), '\n', ' ');
    return absl::InvalidArgumentError(absl::StrCat("job: ", message));
  }
  return job;
}

absl::StatusOr<v1::SolveJob> ReadJobFile(const std::string& path) {
  auto text = common::ReadRegularFile(path, kMaxJobFileBytes, absl::StrCat(path, ": the job file"));
  if (!text.ok()) return text.status();
  auto job = ParseJobJson(*text);
  if (!job.ok())
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", job.status().message()));
  return job;
}

absl::Status InlineJobFiles(v1::SolveJob& job, const std::filesystem::path& job_dir, bool confine) {
  if (job.robot().has_urdf()) {
    TASKSEQ_ASSIGN_OR_RETURN(v1::RobotUpload upload,
                             ReadRobotFiles(job.robot().urdf(), job_dir, confine));
    *job.mutable_robot()->mutable_upload() = std::move(upload);
  }
  if (!job.scene_path().empty()) {
    TASKSEQ_ASSIGN_OR_RETURN(const std::filesystem::path scene,
                             ResolvePath(job_dir, job.scene_path(), confine, "scene_path"));
    TASKSEQ_ASSIGN_OR_RETURN(*job.mutable_scene_yaml(),
                             ReadText(scene, job.scene_path(), "scene_path"));
    job.clear_scene_path();
  }
  return absl::OkStatus();
}

absl::StatusOr<LoadedJob> LoadJob(const v1::SolveJob& given, const std::filesystem::path& job_dir) {
  if (given.tasks_size() == 0) return absl::InvalidArgumentError("tasks: the job has no tasks");
  TASKSEQ_ASSIGN_OR_RETURN(std::vector<sequencing::Task> checked, ToTasks(given.tasks(), "tasks"));
  if (!given.workspace_id().empty() || given.robot().has_robot_id()) {
    return absl::InvalidArgumentError(
        "robot: robot_id and workspace_id name models on a server; give the robot here");
  }
  v1::SolveJob job = given;
  TASKSEQ_RETURN_IF_ERROR(InlineJobFiles(job, job_dir));
  LoadedJob out;
  out.name = job.name().empty() ? "job" : job.name();
  std::shared_ptr<const LoadedRobot> robot;
  if (job.robot().has_upload()) {
    // A job file's robot is the user's own: trusted.
    TASKSEQ_ASSIGN_OR_RETURN(robot,
                             LoadRobot(job.robot().upload(), /*read_collada=*/true,
                                       given.robot().has_urdf() ? "robot.urdf" : "robot.upload"));
    out.notes = robot->model.warnings;
    out.notes.push_back(robot->description);
  }
  TASKSEQ_ASSIGN_OR_RETURN(out.cell, BuildCell(WorkspaceSpecOf(job), robot.get()));
  out.planar = dynamic_cast<const sequencing::PlanarCell*>(out.cell.get());
  TASKSEQ_ASSIGN_OR_RETURN(out.problem, ToProblem(job, *out.cell));
  TASKSEQ_ASSIGN_OR_RETURN(out.options, ToOptions(job.options()));
  return out;
}

}  // namespace taskseq::server
