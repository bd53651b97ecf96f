#pragma once

/// @file
/// Planar scenes: a planar revolute arm (links as segments in the plane z = 0) among
/// axis-aligned boxes. Two checkers for the same scene: FCL with links as thin boxes and
/// obstacles extruded along z (the product's path), and an exact segment-versus-box test
/// (the reference, and fast enough to rasterise a C-space).

#include <memory>
#include <vector>

#include <Eigen/Core>
#include "absl/status/statusor.h"

#include "core/collision/checkers.h"
#include "core/collision/fcl_world.h"

namespace taskseq::collision {

/// An axis-aligned box in the plane, by its corners [m].
struct PlanarBox {
  Eigen::Vector2d min;
  Eigen::Vector2d max;
};

/// Link thickness FCL uses for planar links [m]: thin enough that it agrees with the
/// zero-thickness segments of the seed paper away from grazing contacts.
inline constexpr double kPlanarLinkThickness = 1e-4;

/// An FclWorld for a planar arm with base at the origin; InvalidArgument for empty or
/// inverted boxes, naming them ("obstacles[1]: min > max").
absl::StatusOr<std::unique_ptr<FclWorld>> MakePlanarFclWorld(
    const std::vector<double>& link_lengths, double joint_lower, double joint_upper,
    const std::vector<PlanarBox>& boxes, double thickness = kPlanarLinkThickness);

/// Exact checker: the arm's link segments against the boxes (closed sets). Thread-safe.
class PlanarSegmentWorld final : public ConfigurationChecker {
 public:
  PlanarSegmentWorld(std::vector<double> link_lengths, std::vector<PlanarBox> boxes);
  bool IsFree(const Eigen::VectorXd& q) const override;

 private:
  std::vector<double> link_lengths_;
  std::vector<PlanarBox> boxes_;
};

}  // namespace taskseq::collision
