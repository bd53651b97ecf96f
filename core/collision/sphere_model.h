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

/// Spheres as structure of arrays, for passes that SIMD can run over: sphere i has its centre
/// at (x[i], y[i], z[i]) [m] in one frame and radius r[i] [m].
struct SphereSpan {
  const double* x;
  const double* y;
  const double* z;
  const double* r;
  Eigen::Index size;
};

/// An obstacle as a primitive that contains it (a mesh by its box in G), posed in the world.
class ObstacleBound {
 public:
  /// The bound of `obstacle`.
  static ObstacleBound Of(const Obstacle& obstacle);

  /// True when the sphere of radius `r` [m] centred at `c_W` comes within its radius of the
  /// bound. A box in W around the bound rejects most spheres before the exact distance.
  bool Touches(const Eigen::Vector3d& c_W, double r) const {
    return BoxReaches(c_W, r) && DistanceTouches(c_W, r);
  }

  /// True when some sphere of `spheres` (centres in W) touches the bound.
  bool AnyTouches(const SphereSpan& spheres) const;

 private:
  enum class Kind { kBox, kSphere, kCylinder, kCapsule };
  // Inline: most spheres a pass tests are far from most obstacles, and this rejects them.
  bool BoxReaches(const Eigen::Vector3d& c_W, double r) const {
    for (int d = 0; d < 3; ++d) {
      if (c_W[d] + r <= box_W_.min()[d] || c_W[d] - r >= box_W_.max()[d]) return false;
    }
    return true;
  }
  bool DistanceTouches(const Eigen::Vector3d& c_W, double r) const;
  ObstacleBound(Kind kind, const Eigen::Isometry3d& X_WG, const Eigen::Vector3d& half_size,
                double radius);

  Kind kind_;
  Eigen::Matrix3d R_GW_;
  Eigen::Vector3d p_GW_;
  Eigen::Vector3d half_size_;  // box: half edges; cylinder and capsule: z is half the length
  double radius_;
  Eigen::AlignedBox3d box_W_;  // holds the bound
};

/// True if some sphere of `a` overlaps some sphere of `b` (both in one frame), given boxes
/// `box_a` and `box_b` that hold each set's spheres whole.
bool SpheresOverlap(const SphereSpan& a, const Eigen::AlignedBox3d& box_a, const SphereSpan& b,
                    const Eigen::AlignedBox3d& box_b);

}  // namespace taskseq::collision
