#include "core/collision/fcl_world.h"

#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "core/collision/motion_checker.h"
#include "core/collision/planar_scene.h"
#include "core/common/random.h"

namespace taskseq::collision {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::VectorXd Q(std::initializer_list<double> v) {
  Eigen::VectorXd q(v.size());
  int i = 0;
  for (double x : v) q[i++] = x;
  return q;
}

// A one-link arm along x of length 1 with a thin box link, and one obstacle.
std::unique_ptr<FclWorld> OneLinkWorld(const Shape& obstacle, const Eigen::Vector3d& where) {
  const auto chain = kinematics::SerialChain::Planar({1.0}, -kPi, kPi);
  LinkGeometry link{1, Shape::Box({1.0, 0.02, 0.02}), Eigen::Isometry3d::Identity()};
  link.X_LG.translation() = Eigen::Vector3d(0.5, 0, 0);
  Obstacle o{"o", obstacle, Eigen::Isometry3d::Identity()};
  o.X_WG.translation() = where;
  auto world = FclWorld::Create(chain, Eigen::Isometry3d::Identity(), {link}, {o});
  EXPECT_TRUE(world.ok()) << world.status();
  return *std::move(world);
}

TEST(FclWorldTest, EveryPrimitiveAndAMeshCollides) {
  auto mesh = std::make_shared<TriangleMesh>();
  // A tetrahedron around (0.7, 0, 0).
  mesh->vertices = {{-0.1, -0.1, -0.1}, {0.1, -0.1, -0.1}, {0, 0.1, -0.1}, {0, 0, 0.1}};
  mesh->triangles = {{0, 1, 2}, {0, 1, 3}, {1, 2, 3}, {0, 2, 3}};
  const Shape shapes[] = {Shape::Box({0.2, 0.2, 0.2}), Shape::Sphere(0.1),
                          Shape::Cylinder(0.1, 0.3), Shape::Capsule(0.1, 0.3), Shape::Mesh(mesh)};
  for (const Shape& shape : shapes) {
    const auto world = OneLinkWorld(shape, {0.7, 0, 0});
    EXPECT_FALSE(world->IsFree(Q({0.0}))) << static_cast<int>(shape.kind);     // link over it
    EXPECT_TRUE(world->IsFree(Q({kPi / 2}))) << static_cast<int>(shape.kind);  // turned away
  }
}

TEST(FclWorldTest, KeepsItsGeometryAsGivenForDrawing) {
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}};
  mesh->triangles = {{0, 1, 2}};
  const auto chain = kinematics::SerialChain::Planar({1.0, 0.5}, -kPi, kPi);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  LinkGeometry link{2, Shape::Mesh(mesh), Eigen::Isometry3d::Identity()};
  link.X_LG.translation() = Eigen::Vector3d(0.25, 0, 0);
  Obstacle o{"pillar", Shape::Cylinder(0.1, 2.0), Eigen::Isometry3d::Identity()};
  o.X_WG.translation() = Eigen::Vector3d(3, 0, 0);
  const auto world = FclWorld::Create(chain, X_WB, {link}, {o});
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_TRUE((*world)->X_WB().isApprox(X_WB));
  ASSERT_EQ((*world)->link_geometries().size(), 1u);
  EXPECT_EQ((*world)->link_geometries()[0].link, 2);
  EXPECT_EQ((*world)->link_geometries()[0].shape.mesh, mesh);  // shared, not copied
  EXPECT_TRUE((*world)->link_geometries()[0].X_LG.isApprox(link.X_LG));
  ASSERT_EQ((*world)->obstacles().size(), 1u);
  EXPECT_EQ((*world)->obstacles()[0].name, "pillar");
  EXPECT_EQ((*world)->obstacles()[0].shape.kind, ShapeKind::kCylinder);
  EXPECT_DOUBLE_EQ((*world)->obstacles()[0].shape.length, 2.0);
  EXPECT_TRUE((*world)->obstacles()[0].X_WG.isApprox(o.X_WG));
}

TEST(FclWorldTest, BroadphaseAndAllPairsAgree) {
  const std::vector<PlanarBox> boxes = {{Eigen::Vector2d(-0.7, 2.1), Eigen::Vector2d(1.5, 4.1)},
                                        {Eigen::Vector2d(2, -2), Eigen::Vector2d(6, -1)},
                                        {Eigen::Vector2d(-3, -3), Eigen::Vector2d(-1, -1.75)}};
  auto broad = MakePlanarFclWorld({2.0, 2.0}, -2 * kPi, 2 * kPi, boxes);
  ASSERT_TRUE(broad.ok());
  // The same scene with all pairs instead of the AABB tree.
  const auto chain = kinematics::SerialChain::Planar({2.0, 2.0}, -2 * kPi, 2 * kPi);
  std::vector<LinkGeometry> links;
  std::vector<Obstacle> obstacles;
  for (int i = 1; i <= 2; ++i) {
    LinkGeometry g{i, Shape::Box({2.0, kPlanarLinkThickness, kPlanarLinkThickness}),
                   Eigen::Isometry3d::Identity()};
    g.X_LG.translation() = Eigen::Vector3d(1.0, 0, 0);
    links.push_back(g);
  }
  for (const PlanarBox& b : boxes) {
    Obstacle o{"box", Shape::Box({b.max.x() - b.min.x(), b.max.y() - b.min.y(), 1.0}),
               Eigen::Isometry3d::Identity()};
    o.X_WG.translation() << 0.5 * (b.min + b.max), 0.0;
    obstacles.push_back(o);
  }
  FclWorldOptions all_pairs;
  all_pairs.use_broadphase = false;
  auto brute = FclWorld::Create(chain, Eigen::Isometry3d::Identity(), links, obstacles, all_pairs);
  ASSERT_TRUE(brute.ok());
  const PlanarSegmentWorld exact({2.0, 2.0}, boxes);
  common::Rng rng(4);
  int disagreements = 0;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::VectorXd q = Q({rng.Uniform(-kPi, kPi), rng.Uniform(-kPi, kPi)});
    EXPECT_EQ((*broad)->IsFree(q), (*brute)->IsFree(q));
    disagreements += (*broad)->IsFree(q) != exact.IsFree(q);
  }
  // Only grazing contacts within the 0.1 mm link thickness may differ.
  EXPECT_LE(disagreements, 2);
  EXPECT_GE((*broad)->num_checks(), 5000);
}

TEST(FclWorldTest, SelfCollisionSkipsAdjacentAndDisabledPairs) {
  const auto chain = kinematics::SerialChain::Planar({1.0, 1.0, 1.0}, -kPi, kPi);
  std::vector<LinkGeometry> links;
  for (int i = 1; i <= 3; ++i) {
    LinkGeometry g{i, Shape::Box({1.0, 0.05, 0.05}), Eigen::Isometry3d::Identity()};
    g.X_LG.translation() = Eigen::Vector3d(0.5, 0, 0);
    links.push_back(g);
  }
  auto world = FclWorld::Create(chain, Eigen::Isometry3d::Identity(), links, {});
  ASSERT_TRUE(world.ok());
  EXPECT_EQ((*world)->num_self_pairs(), 1);  // links 1 and 3
  EXPECT_TRUE((*world)->IsFree(Q({0, 0, 0})));
  // Fold link 3 back over link 1: 0, +170 deg, +170 deg.
  const double fold = 170.0 * kPi / 180.0;
  EXPECT_FALSE((*world)->IsFree(Q({0, fold, fold})));
  FclWorldOptions options;
  options.disabled_pairs = {{3, 1}};
  auto relaxed = FclWorld::Create(chain, Eigen::Isometry3d::Identity(), links, {}, options);
  ASSERT_TRUE(relaxed.ok());
  EXPECT_EQ((*relaxed)->num_self_pairs(), 0);
  EXPECT_TRUE((*relaxed)->IsFree(Q({0, fold, fold})));
}

TEST(FclWorldTest, BadGeometryIsAnErrorNamingIt) {
  const auto chain = kinematics::SerialChain::Planar({1.0}, -kPi, kPi);
  auto bad_link = FclWorld::Create(chain, Eigen::Isometry3d::Identity(),
                                   {{9, Shape::Sphere(0.1), Eigen::Isometry3d::Identity()}}, {});
  ASSERT_FALSE(bad_link.ok());
  EXPECT_NE(bad_link.status().message().find("links[0]: link 9"), std::string::npos);
  auto bad_box = FclWorld::Create(chain, Eigen::Isometry3d::Identity(), {},
                                  {{"o", Shape::Box({1, 0, 1}), Eigen::Isometry3d::Identity()}});
  ASSERT_FALSE(bad_box.ok());
  EXPECT_NE(bad_box.status().message().find("obstacles[0]: box size"), std::string::npos);
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices = {{0, 0, 0}};
  mesh->triangles = {{0, 1, 2}};
  EXPECT_FALSE(FclWorld::Create(chain, Eigen::Isometry3d::Identity(), {},
                                {{"m", Shape::Mesh(mesh), Eigen::Isometry3d::Identity()}})
                   .ok());
  EXPECT_FALSE(
      MakePlanarFclWorld({2.0}, -1, 1, {{Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 2)}}).ok());
}

// Meshes are built side by side before the links are read in order: a bad mesh is still
// reported under its own field, after good ones, and never reaches the sphere fitting.
TEST(FclWorldTest, ABadLinkMeshIsAnErrorNamingItsField) {
  const auto chain = kinematics::SerialChain::Planar({1.0}, -kPi, kPi);
  auto good = std::make_shared<TriangleMesh>();
  good->vertices = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}};
  good->triangles = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  auto not_finite = std::make_shared<TriangleMesh>(*good);
  not_finite->vertices[3].z() = std::numeric_limits<double>::quiet_NaN();
  auto bad_index = std::make_shared<TriangleMesh>(*good);
  bad_index->triangles[1][2] = 7;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  for (const bool spheres : {true, false}) {
    FclWorldOptions options;
    options.sphere_prefilter = spheres;
    auto nan = FclWorld::Create(
        chain, I, {{1, Shape::Mesh(good), I}, {1, Shape::Mesh(not_finite), I}}, {}, options);
    ASSERT_FALSE(nan.ok());
    EXPECT_NE(nan.status().message().find("links[1]: mesh vertex is not finite"), std::string::npos)
        << nan.status();
    auto index = FclWorld::Create(chain, I, {{1, Shape::Mesh(good), I}},
                                  {{"o", Shape::Mesh(bad_index), I}}, options);
    ASSERT_FALSE(index.ok());
    EXPECT_NE(index.status().message().find("obstacles[0]: triangle 1 names vertex 7 of 4"),
              std::string::npos)
        << index.status();
    EXPECT_TRUE(FclWorld::Create(chain, I, {{1, Shape::Mesh(good), I}}, {}, options).ok());
  }
}

TEST(MotionCheckerTest, FindsAThinWallBetweenFreeEnds) {
  // One link of length 1; a thin wall the tip sweeps through at angle 0.
  const auto world = OneLinkWorld(Shape::Box({0.02, 0.02, 0.2}), {0.9, 0, 0});
  const kinematics::JointSpace space = kinematics::JointSpace::Symmetric(1, kPi);
  const MotionChecker motion(space, *world, 0.005);
  EXPECT_TRUE(world->IsFree(Q({-0.5})));
  EXPECT_TRUE(world->IsFree(Q({0.5})));
  EXPECT_FALSE(motion.IsFree(Q({-0.5}), Q({0.5})));
  EXPECT_TRUE(motion.IsFree(Q({0.2}), Q({1.0})));
  EXPECT_EQ(motion.num_motions(), 2);
  EXPECT_EQ(motion.num_invalid(), 1);
  // Bisection: the midpoint (in the wall) is the first interior sample.
  const long before = world->num_checks();
  EXPECT_FALSE(motion.IsInteriorFree(Q({-0.5}), Q({0.5})));
  EXPECT_EQ(world->num_checks() - before, 1);
}

}  // namespace
}  // namespace taskseq::collision
