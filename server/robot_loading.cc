#include "server/robot_loading.h"

#include <array>
#include <cmath>
#include <map>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "api/field_paths.h"
#include "core/common/status_macros.h"
#include "core/model/mesh_source.h"
#include "server/field_conversion.h"

namespace taskseq::server {

namespace {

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

}  // namespace

absl::StatusOr<std::shared_ptr<const LoadedRobot>> LoadRobot(const v1::RobotUpload& upload,
                                                             bool read_collada,
                                                             const std::string& robot_field) {
  const auto field = [&](absl::string_view name) {
    return api::RobotUploadField(robot_field, name);
  };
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
    if (!chain.ok()) return api::Prefixed(chain.status(), field("tcp") + ": ");
    m.chain = *std::move(chain);
  }
  TASKSEQ_ASSIGN_OR_RETURN(robot->ik, ToIkChoice(upload.ik(), field("ik")));
  auto ik = kinematics::MakeIkSolver(m.chain, robot->ik);
  // The solver's message starts "ik: ...".
  if (!ik.ok()) return api::Prefixed(ik.status(), robot_field.empty() ? "" : robot_field + ".");
  robot->description = absl::StrCat("robot '", m.name, "': ", m.chain.dof(),
                                    " joints, IK: ", (*ik)->description(), ", ", m.geometry.size(),
                                    " link geometries (", m.num_triangles, " mesh triangles)");
  return std::shared_ptr<const LoadedRobot>(std::move(robot));
}

}  // namespace taskseq::server
