#pragma once

/// @file
/// A pose as a request sends it, to the core's, with errors under the field that holds it.
#include <string>

#include "absl/status/statusor.h"

#include "core/geometry/pose.h"
#include "taskseq/v1/planner.pb.h"

namespace taskseq::server {

/// The pose a request sent in `field`: its orientation is a unit quaternion (identity when
/// unset); errors name `field`.
absl::StatusOr<geometry::Pose> ToPose(const v1::Pose& pose, const std::string& field);

}  // namespace taskseq::server
