#include "core/collision/convex_hull.h"

#include <memory>
#include <numbers>

#include <gtest/gtest.h>

#include "core/collision/fcl_world.h"
#include "core/common/random.h"
#include "tests/collision/same_verdicts.h"

namespace taskseq::collision {
namespace {

constexpr double kPi = std::numbers::pi;

// Appends the closed surface of the box [lo, hi] to `mesh`.
void AddBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, TriangleMesh& mesh) {
  const int base = static_cast<int>(mesh.vertices.size());
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                               i & 4 ? hi.z() : lo.z());
  }
  for (const std::array<int, 4>& f : std::vector<std::array<int, 4>>{
           {0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}}) {
    mesh.triangles.push_back({base + f[0], base + f[1], base + f[2]});
    mesh.triangles.push_back({base + f[0], base + f[2], base + f[3]});
  }
}

// The signed distance of p from the plane of `t`, positive outside.
double Outside(const ConvexHull& hull, const std::array<int, 3>& t, const Eigen::Vector3d& p) {
  const Eigen::Vector3d& a = hull.vertices[t[0]];
  const Eigen::Vector3d n = (hull.vertices[t[1]] - a).cross(hull.vertices[t[2]] - a).normalized();
  return n.dot(p - a);
}

TEST(ConvexHullTest, ACubeWithAPointInsideHasItsEightCornersAndOutwardTriangles) {
  TriangleMesh cube;
  AddBox(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1), cube);
  cube.vertices.emplace_back(0.2, 0.1, -0.3);
  const std::optional<ConvexHull> hull = HullOf(cube);
  ASSERT_TRUE(hull.has_value());
  EXPECT_EQ(hull->vertices.size(), 8u);
  EXPECT_EQ(hull->triangles.size(), 12u);
  for (const std::array<int, 3>& t : hull->triangles) {
    EXPECT_LT(Outside(*hull, t, Eigen::Vector3d::Zero()), -0.99);  // the centre is inside
  }
}

TEST(ConvexHullTest, HoldsEveryVertexOfANonConvexMesh) {
  TriangleMesh l_shape;
  AddBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.4, 0.05, 0.05), l_shape);
  AddBox(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.05, 0.3, 0.05), l_shape);
  common::Rng rng(3);
  for (int i = 0; i < 300; ++i) {
    l_shape.vertices.emplace_back(rng.Uniform(0, 0.05), rng.Uniform(0, 0.3), rng.Uniform(0, 0.05));
  }
  const std::optional<ConvexHull> hull = HullOf(l_shape);
  ASSERT_TRUE(hull.has_value());
  EXPECT_LE(hull->vertices.size(), 16u);
  for (const Eigen::Vector3d& p : l_shape.vertices) {
    for (const std::array<int, 3>& t : hull->triangles) ASSERT_LE(Outside(*hull, t, p), 0.0);
  }
}

TEST(ConvexHullTest, AFlatMeshHasNone) {
  TriangleMesh square;
  square.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_FALSE(HullOf(square).has_value());
  EXPECT_FALSE(HullOf(TriangleMesh{}).has_value());
}

// A planar arm of three L-shaped mesh links among a box and an L-shaped mesh obstacle: the
// hulls touch where the meshes do not (inside each L's corner), so they must decide nothing
// there, and the verdicts with every bound must be those of the meshes alone.
TEST(ConvexHullTest, HullsKeepTheMeshVerdictsOfAnArmOfNonConvexLinks) {
  auto l_mesh = std::make_shared<TriangleMesh>();
  AddBox(Eigen::Vector3d(0, -0.02, -0.02), Eigen::Vector3d(0.35, 0.02, 0.02), *l_mesh);
  AddBox(Eigen::Vector3d(0.31, -0.02, -0.02), Eigen::Vector3d(0.35, 0.2, 0.02), *l_mesh);
  const auto chain = kinematics::SerialChain::Planar({0.35, 0.35, 0.35}, -kPi, kPi);
  std::vector<LinkGeometry> links;
  // Each link tilted and at its own height: coplanar faces would make FCL's own verdict
  // depend on the order of a pair.
  for (int i = 1; i <= 3; ++i) {
    LinkGeometry link{i, Shape::Mesh(l_mesh), Eigen::Isometry3d::Identity()};
    link.X_LG.translate(Eigen::Vector3d(0, 0, 0.007 * i));
    link.X_LG.rotate(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitX()));
    links.push_back(link);
  }
  Obstacle box{"box", Shape::Box({0.1, 0.1, 0.3}), Eigen::Isometry3d::Identity()};
  box.X_WG.translation() = Eigen::Vector3d(0.55, 0.35, 0);
  Obstacle corner{"corner", Shape::Mesh(l_mesh), Eigen::Isometry3d::Identity()};
  corner.X_WG.translation() = Eigen::Vector3d(-0.6, -0.5, 0.003);
  corner.X_WG.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()));
  FclWorldOptions exact_options;
  exact_options.sphere_prefilter = false;
  auto exact =
      FclWorld::Create(chain, Eigen::Isometry3d::Identity(), links, {box, corner}, exact_options);
  auto bounded = FclWorld::Create(chain, Eigen::Isometry3d::Identity(), links, {box, corner});
  ASSERT_TRUE(exact.ok() && bounded.ok());
  common::Rng rng(8);
  const int colliding = testing::CollidingWithTheSameVerdicts(**exact, **bounded, rng, 5000);
  EXPECT_GT(colliding, 500);
  EXPECT_LT((*bounded)->num_exact_checks(), 5000);
}

}  // namespace
}  // namespace taskseq::collision
