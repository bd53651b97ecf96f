#pragma once

/// @file
/// What every conversion of a request to core values shares: a pose, and an error under
/// the field that holds it.
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

#include "core/geometry/pose.h"
#include "taskseq/v1/planner.pb.h"

namespace taskseq::server {

/// The pose a request sent in `field`: its orientation is a unit quaternion (identity when
/// unset); errors name `field`.
absl::StatusOr<geometry::Pose> ToPose(const v1::Pose& pose, const std::string& field);

/// `s` with `prefix` before its message (the field path it belongs under).
absl::Status Prefixed(const absl::Status& s, absl::string_view prefix);

}  // namespace taskseq::server
