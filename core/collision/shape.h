#pragma once

/// @file
/// Collision geometry, as value types: primitives and triangle meshes, in their own frame G.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace taskseq::collision {

/// A triangle mesh in its frame G [m]. Shared, immutable once built.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// What a shape is.
enum class ShapeKind { kBox, kSphere, kCylinder, kCapsule, kMesh };

/// A collision shape centred on its frame G. Cylinders and capsules lie along G's z axis.
struct Shape {
  ShapeKind kind = ShapeKind::kBox;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  ///< Box: full edge lengths [m].
  double radius = 0.0;                                 ///< Sphere, cylinder, capsule [m].
  double length = 0.0;                                 ///< Cylinder, capsule: along z [m].
  std::shared_ptr<const TriangleMesh> mesh;            ///< Mesh only.

  static Shape Box(const Eigen::Vector3d& size) { return {ShapeKind::kBox, size, 0, 0, nullptr}; }
  static Shape Sphere(double r) { return {ShapeKind::kSphere, {}, r, 0, nullptr}; }
  static Shape Cylinder(double r, double l) { return {ShapeKind::kCylinder, {}, r, l, nullptr}; }
  static Shape Capsule(double r, double l) { return {ShapeKind::kCapsule, {}, r, l, nullptr}; }
  static Shape Mesh(std::shared_ptr<const TriangleMesh> m) {
    return {ShapeKind::kMesh, {}, 0, 0, std::move(m)};
  }
};

/// A shape fixed to link `link` of a chain (0 = base), at X_LG in the link frame.
struct LinkGeometry {
  int link = 0;
  Shape shape;
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();
};

/// An environment obstacle at X_WG in the world frame.
struct Obstacle {
  std::string name;
  Shape shape;
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
};

}  // namespace taskseq::collision
