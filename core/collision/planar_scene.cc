#include "core/collision/planar_scene.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace taskseq::collision {

namespace {

// Liang-Barsky: does the segment p0 -> p1 meet the closed box?
bool SegmentHitsBox(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const PlanarBox& box) {
  double t0 = 0.0;
  double t1 = 1.0;
  const Eigen::Vector2d d = p1 - p0;
  for (int axis = 0; axis < 2; ++axis) {
    if (std::abs(d[axis]) < 1e-15) {
      if (p0[axis] < box.min[axis] || p0[axis] > box.max[axis]) return false;
      continue;
    }
    double ta = (box.min[axis] - p0[axis]) / d[axis];
    double tb = (box.max[axis] - p0[axis]) / d[axis];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

absl::StatusOr<std::unique_ptr<FclWorld>> MakePlanarFclWorld(
    const std::vector<double>& link_lengths, double joint_lower, double joint_upper,
    const std::vector<PlanarBox>& boxes, double thickness) {
  if (link_lengths.empty()) return absl::InvalidArgumentError("link_lengths: no links");
  for (size_t i = 0; i < link_lengths.size(); ++i) {
    if (!(link_lengths[i] > 0.0) || !std::isfinite(link_lengths[i])) {
      return absl::InvalidArgumentError(absl::StrCat("link_lengths[", i, "]: must be > 0"));
    }
  }
  const kinematics::SerialChain chain =
      kinematics::SerialChain::Planar(link_lengths, joint_lower, joint_upper);
  std::vector<LinkGeometry> links;
  for (size_t i = 0; i < link_lengths.size(); ++i) {
    LinkGeometry g;
    g.link = static_cast<int>(i) + 1;
    g.shape = Shape::Box(Eigen::Vector3d(link_lengths[i], thickness, thickness));
    g.X_LG.translation() = Eigen::Vector3d(link_lengths[i] / 2, 0, 0);
    links.push_back(g);
  }
  std::vector<Obstacle> obstacles;
  for (size_t i = 0; i < boxes.size(); ++i) {
    const PlanarBox& b = boxes[i];
    if (!b.min.allFinite() || !b.max.allFinite() || (b.max - b.min).minCoeff() <= 0.0) {
      return absl::InvalidArgumentError(
          absl::StrCat("obstacles[", i, "]: min must be below max on both axes"));
    }
    Obstacle o;
    o.name = absl::StrCat("box", i);
    o.shape = Shape::Box(Eigen::Vector3d(b.max.x() - b.min.x(), b.max.y() - b.min.y(), 1.0));
    o.X_WG.translation() << 0.5 * (b.min + b.max), 0.0;
    obstacles.push_back(o);
  }
  return FclWorld::Create(chain, Eigen::Isometry3d::Identity(), std::move(links),
                          std::move(obstacles));
}

PlanarSegmentWorld::PlanarSegmentWorld(std::vector<double> link_lengths,
                                       std::vector<PlanarBox> boxes)
    : link_lengths_(std::move(link_lengths)), boxes_(std::move(boxes)) {}

bool PlanarSegmentWorld::IsFree(const Eigen::VectorXd& q) const {
  CountCheck();
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double heading = 0.0;
  for (size_t i = 0; i < link_lengths_.size(); ++i) {
    heading += q[static_cast<Eigen::Index>(i)];
    const Eigen::Vector2d next =
        p + link_lengths_[i] * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    for (const PlanarBox& box : boxes_) {
      if (SegmentHitsBox(p, next, box)) return false;
    }
    p = next;
  }
  return true;
}

}  // namespace taskseq::collision
