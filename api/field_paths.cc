#include "api/field_paths.h"

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace taskseq::api {

absl::Status Prefixed(const absl::Status& s, absl::string_view prefix) {
  return absl::Status(s.code(), absl::StrCat(prefix, s.message()));
}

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

}  // namespace taskseq::api
