#pragma once

/// @file
/// Conservative sphere bounds for collision geometry, and sphere tests against obstacles laid
/// out as structure of arrays for SIMD. A robot whose spheres touch nothing is free; where
/// spheres touch, the exact check decides, so verdicts stay those of the exact geometry.

#include <Eigen/Geometry>

#include "core/collision/shape.h"

namespace taskseq::collision {

/// Spheres in one frame: column i of `centers` [m] has radius `radii[i]` [m].
struct SphereSet {
  Eigen::Matrix3Xd centers;
  Eigen::ArrayXd radii;

  /// Number of spheres.
  int size() const { return static_cast<int>(radii.size()); }
};

/// At most `max_spheres` spheres in G whose union holds the shape's surface. For a mesh every
/// triangle lies inside one sphere (its three vertices do, and a sphere is convex), so the
/// bound is conservative by construction; primitives are covered slab by slab along their
/// longest axis.
SphereSet EnclosingSpheres(const Shape& shape, int max_spheres = 16);

/// An obstacle as a primitive that contains it (a mesh by its box in G), posed in the world.
class ObstacleBound {
 public:
  /// The bound of `obstacle`.
  static ObstacleBound Of(const Obstacle& obstacle);

  /// Sets touching[i] when sphere i (centre in W) comes within its radius of the bound.
  void Touching(const Eigen::Ref<const Eigen::Matrix3Xd>& centers_W,
                const Eigen::Ref<const Eigen::ArrayXd>& radii,
                Eigen::Array<bool, Eigen::Dynamic, 1>& touching) const;

 private:
  enum class Kind { kBox, kSphere, kCylinder, kCapsule };
  ObstacleBound(Kind kind, const Eigen::Isometry3d& X_WG, const Eigen::Vector3d& half_size,
                double radius);

  Kind kind_;
  Eigen::Matrix3d R_GW_;
  Eigen::Vector3d p_GW_;
  Eigen::Vector3d half_size_;  // box: half edges; cylinder and capsule: z is half the length
  double radius_;
};

/// True if some sphere of `a` overlaps some sphere of `b` (both in one frame).
bool SpheresOverlap(const Eigen::Ref<const Eigen::Matrix3Xd>& centers_a,
                    const Eigen::Ref<const Eigen::ArrayXd>& radii_a,
                    const Eigen::Ref<const Eigen::Matrix3Xd>& centers_b,
                    const Eigen::Ref<const Eigen::ArrayXd>& radii_b);

}  // namespace taskseq::collision
