#include "api/job_files.h"

#include <algorithm>

#include <google/protobuf/util/json_util.h>

#include "absl/strings/str_cat.h"
#include "api/field_paths.h"
#include "core/common/read_file.h"
#include "core/common/status_macros.h"
#include "core/model/mesh_source.h"
#include "core/model/urdf_model.h"

namespace taskseq::api {

namespace {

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

}  // namespace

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

}  // namespace taskseq::api
