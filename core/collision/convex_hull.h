#pragma once

/// @file
/// The convex hull of a mesh, a bound between its spheres and the mesh itself: where two
/// geometries' spheres touch but their hulls do not, the meshes cannot touch either, and one
/// GJK test on a few hundred hull vertices replaces a BVH traversal of thousands of triangles.

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/collision/shape.h"

namespace taskseq::collision {

/// A convex polytope in G: its vertices [m], and triangles that cover its surface, each
/// counter-clockwise seen from outside.
struct ConvexHull {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// The convex hull of the mesh's vertices, grown by a micrometre's fraction about its centre so
/// that rounding never leaves a vertex outside. nullopt when the vertices span no volume
/// (a flat or degenerate mesh) or have no finite hull.
std::optional<ConvexHull> HullOf(const TriangleMesh& mesh);

}  // namespace taskseq::collision
