#include "server/field_conversion.h"

#include "absl/strings/str_cat.h"

namespace taskseq::server {

absl::StatusOr<geometry::Pose> ToPose(const v1::Pose& pose, const std::string& field) {
  const auto& p = pose.position();
  if (!pose.has_orientation()) {
    return geometry::Pose::FromQuaternion(p.x(), p.y(), p.z(), 0, 0, 0, 1, field);
  }
  const auto& q = pose.orientation();
  return geometry::Pose::FromQuaternion(p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w(), field);
}

}  // namespace taskseq::server
