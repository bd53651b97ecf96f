#pragma once

/// @file
/// Errors under the field paths of the proto: what the server names and a client renames
/// when it sent a field in another form than its job file holds.
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace taskseq::api {

/// `s` with `prefix` before its message (the field path it belongs under).
absl::Status Prefixed(const absl::Status& s, absl::string_view prefix);

/// The path of a RobotUpload's field `name` when the upload came as `robot_field`: "" for
/// UploadRobot's request ("urdf_xml"), "robot.upload" in a job ("robot.upload.urdf_xml"),
/// or "robot.urdf" when it was read from a UrdfRobot's files, whose fields name them
/// ("robot.urdf.path", "robot.urdf.srdf_path", "robot.urdf.tcp").
std::string RobotUploadField(const std::string& robot_field, absl::string_view name);

/// `status` with a leading "robot.upload.<field>" named as RobotUploadField("robot.urdf")
/// does: for a client that read its job's robot.urdf into robot.upload before sending it.
absl::Status AsUrdfRobotError(const absl::Status& status);

}  // namespace taskseq::api
