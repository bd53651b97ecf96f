#include "core/collision/sphere_model.h"

#include <numbers>
#include <tuple>
#include <utility>

#include <gtest/gtest.h>

#include "core/collision/fcl_world.h"
#include "core/common/random.h"
#include "tests/collision/same_verdicts.h"

namespace taskseq::collision {
namespace {

constexpr double kPi = std::numbers::pi;

bool InSomeSphere(const SphereSet& s, const Eigen::Vector3d& p) {
  for (int i = 0; i < s.size(); ++i) {
    if ((s.centers.col(i) - p).norm() <= s.radii[i]) return true;
  }
  return false;
}

Eigen::Vector3d UnitVector(common::Rng& rng) {
  const double z = rng.Uniform(-1, 1);
  const double phi = rng.Uniform(0, 2 * kPi);
  const double r = std::sqrt(1 - z * z);
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// Points on the surface of a primitive in G.
Eigen::Vector3d SurfacePoint(const Shape& shape, common::Rng& rng) {
  switch (shape.kind) {
    case ShapeKind::kBox: {
      Eigen::Vector3d p;
      for (int i = 0; i < 3; ++i) p[i] = rng.Uniform(-0.5, 0.5) * shape.box_size[i];
      const int face = static_cast<int>(rng.Below(3));
      p[face] = (rng.Uniform() < 0.5 ? -0.5 : 0.5) * shape.box_size[face];
      return p;
    }
    case ShapeKind::kSphere:
      return shape.radius * UnitVector(rng);
    case ShapeKind::kCylinder: {
      const double phi = rng.Uniform(0, 2 * kPi);
      const double r = rng.Uniform() < 0.3 ? rng.Uniform(0, shape.radius) : shape.radius;
      const double z = r < shape.radius ? (rng.Uniform() < 0.5 ? -0.5 : 0.5) * shape.length
                                        : rng.Uniform(-0.5, 0.5) * shape.length;
      return {r * std::cos(phi), r * std::sin(phi), z};
    }
    case ShapeKind::kCapsule: {
      Eigen::Vector3d p = shape.radius * UnitVector(rng);
      if (rng.Uniform() < 0.5) {  // the side
        p.head<2>() = shape.radius * p.head<2>().normalized();
        p.z() = rng.Uniform(-0.5, 0.5) * shape.length;
      } else {  // a cap
        p.z() += (p.z() > 0 ? 0.5 : -0.5) * shape.length;
      }
      return p;
    }
    case ShapeKind::kMesh:
      break;
  }
  return Eigen::Vector3d::Zero();
}

TEST(SphereModelTest, PrimitivesLieInsideTheirSpheres) {
  common::Rng rng(5);
  const Shape shapes[] = {Shape::Box({0.6, 0.1, 0.05}), Shape::Box({0.2, 0.2, 0.2}),
                          Shape::Sphere(0.07),          Shape::Cylinder(0.05, 0.5),
                          Shape::Cylinder(0.3, 0.02),   Shape::Capsule(0.04, 0.4),
                          Shape::Capsule(0.1, 0.01)};
  for (const Shape& shape : shapes) {
    for (const int max_spheres : {1, 3, 8}) {
      const SphereSet s = EnclosingSpheres(shape, max_spheres);
      ASSERT_GE(s.size(), 1);
      EXPECT_LE(s.size(), max_spheres);
      for (int k = 0; k < 3000; ++k) {
        const Eigen::Vector3d p = SurfacePoint(shape, rng);
        ASSERT_TRUE(InSomeSphere(s, p)) << static_cast<int>(shape.kind) << " " << p.transpose();
      }
    }
  }
}

TEST(SphereModelTest, SpheresCoverEveryMeshTriangleAndManySpheresAreTighter) {
  // A bent tube: an L of two arms, 0.5 m and 0.3 m, radius 0.04 m.
  auto mesh = std::make_shared<TriangleMesh>();
  constexpr int kRing = 12;
  const auto ring = [&](const Eigen::Vector3d& centre, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b) {
    for (int i = 0; i < kRing; ++i) {
      const double phi = 2 * kPi * i / kRing;
      mesh->vertices.emplace_back(centre + 0.04 * (std::cos(phi) * a + std::sin(phi) * b));
    }
  };
  for (int j = 0; j <= 10; ++j)
    ring({0.05 * j, 0, 0}, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ());
  for (int j = 1; j <= 6; ++j)
    ring({0.5, 0.05 * j, 0}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  const int rings = static_cast<int>(mesh->vertices.size()) / kRing;
  for (int j = 0; j + 1 < rings; ++j) {
    for (int i = 0; i < kRing; ++i) {
      const int a = j * kRing + i;
      const int b = j * kRing + (i + 1) % kRing;
      mesh->triangles.push_back({a, b, a + kRing});
      mesh->triangles.push_back({b, b + kRing, a + kRing});
    }
  }
  const auto volume = [](const SphereSet& s) { return s.radii.cube().sum(); };
  const SphereSet one = EnclosingSpheres(Shape::Mesh(mesh), 1);
  const SphereSet many = EnclosingSpheres(Shape::Mesh(mesh), 8);
  EXPECT_EQ(one.size(), 1);
  EXPECT_GT(many.size(), 2);
  EXPECT_LT(volume(many), 0.25 * volume(one));
  common::Rng rng(8);
  for (const SphereSet* s : {&one, &many}) {
    for (const auto& tri : mesh->triangles) {
      for (int k = 0; k < 20; ++k) {  // points on the triangle, its corners among them
        double u = k < 3 ? (k == 0) : rng.Uniform();
        double v = k < 3 ? (k == 1) : rng.Uniform();
        if (u + v > 1) std::tie(u, v) = std::pair(1 - u, 1 - v);
        const Eigen::Vector3d p = mesh->vertices[tri[0]] +
                                  u * (mesh->vertices[tri[1]] - mesh->vertices[tri[0]]) +
                                  v * (mesh->vertices[tri[2]] - mesh->vertices[tri[0]]);
        ASSERT_TRUE(InSomeSphere(*s, p)) << p.transpose();
      }
    }
  }
}

// ObstacleBound::Touches and AnyTouches agree with FCL's exact sphere-against-shape verdict, away
// from the boundary (within 1e-5 m either way rounding may decide).
TEST(SphereModelTest, TouchingAgreesWithFclForEveryObstacleKind) {
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices = {{-0.1, -0.2, -0.05}, {0.3, -0.2, -0.05}, {0, 0.1, -0.05}, {0, 0, 0.2}};
  mesh->triangles = {{0, 1, 2}, {0, 1, 3}, {1, 2, 3}, {0, 2, 3}};
  const Shape shapes[] = {Shape::Box({0.4, 0.2, 0.1}), Shape::Sphere(0.15),
                          Shape::Cylinder(0.1, 0.4), Shape::Capsule(0.08, 0.3)};
  common::Rng rng(9);
  const auto chain = kinematics::SerialChain::Planar({1.0}, -kPi, kPi);
  for (const Shape& shape : shapes) {
    Obstacle o{"o", shape, Eigen::Isometry3d::Identity()};
    o.X_WG.translate(Eigen::Vector3d(0.1, -0.2, 0.3));
    o.X_WG.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
    const ObstacleBound bound = ObstacleBound::Of(o);
    int touching_count = 0;
    for (int k = 0; k < 2000; ++k) {
      const double r = rng.Uniform(0.01, 0.1);
      const Eigen::Vector3d centre = o.X_WG.translation() + rng.Uniform(0, 0.5) * UnitVector(rng);
      const bool touching = bound.Touches(centre, r);
      // The same verdict as one of three spheres, the others far away.
      const Eigen::Array3d x(centre.x(), 9, -9), y(centre.y(), 9, -9), z(centre.z(), 9, -9);
      const Eigen::Array3d radii(r, r, r);
      ASSERT_EQ(bound.AnyTouches({x.data(), y.data(), z.data(), radii.data(), 3}), touching);
      const auto fcl_touching = [&](double radius) {
        Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
        X_WB.translation() = centre;
        FclWorldOptions exact;
        exact.sphere_prefilter = false;
        auto world = FclWorld::Create(chain, X_WB, {{0, Shape::Sphere(radius), {}}}, {o}, exact);
        return !(*world)->IsFree(Eigen::VectorXd::Zero(1));
      };
      if (fcl_touching(r - 1e-5) == fcl_touching(r + 1e-5)) {
        ASSERT_EQ(touching, fcl_touching(r))
            << static_cast<int>(shape.kind) << " at " << centre.transpose() << " r " << r;
      }
      touching_count += touching;
    }
    EXPECT_GT(touching_count, 200);
    EXPECT_LT(touching_count, 1800);
  }
  // A mesh is bounded by its box: never clear when the mesh touches.
  Obstacle o{"mesh", Shape::Mesh(mesh), Eigen::Isometry3d::Identity()};
  o.X_WG.translate(Eigen::Vector3d(0.2, 0, 0));
  const ObstacleBound bound = ObstacleBound::Of(o);
  for (const auto& v : mesh->vertices) {
    EXPECT_TRUE(bound.Touches(o.X_WG * v, 1e-3));
  }
}

// SpheresOverlap culls each set by the other's box before testing pairs: the same answer as
// every pair tested, on random sets that overlap about half the time.
TEST(SphereModelTest, SpheresOverlapAgreesWithEveryPairTested) {
  common::Rng rng(12);
  const auto random_set = [&](const Eigen::Vector3d& around, std::vector<double>(&rows)[4],
                              Eigen::AlignedBox3d& box) {
    box.setEmpty();
    for (auto& row : rows) row.clear();
    const int n = 1 + static_cast<int>(rng.Below(16));
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d c = around + 0.3 * rng.Uniform() * UnitVector(rng);
      const double r = rng.Uniform(0.01, 0.08);
      for (int k = 0; k < 3; ++k) rows[k].push_back(c[k]);
      rows[3].push_back(r);
      box.extend(c - Eigen::Vector3d::Constant(r));
      box.extend(c + Eigen::Vector3d::Constant(r));
    }
    return SphereSpan{rows[0].data(), rows[1].data(), rows[2].data(), rows[3].data(), n};
  };
  int overlapping = 0;
  for (int k = 0; k < 2000; ++k) {
    std::vector<double> rows_a[4];
    std::vector<double> rows_b[4];
    Eigen::AlignedBox3d box_a;
    Eigen::AlignedBox3d box_b;
    const SphereSpan a = random_set(Eigen::Vector3d::Zero(), rows_a, box_a);
    const SphereSpan b = random_set(Eigen::Vector3d(rng.Uniform(0, 0.6), 0, 0), rows_b, box_b);
    bool any = false;
    for (Eigen::Index i = 0; i < a.size; ++i) {
      for (Eigen::Index j = 0; j < b.size; ++j) {
        const Eigen::Vector3d d(a.x[i] - b.x[j], a.y[i] - b.y[j], a.z[i] - b.z[j]);
        any = any || d.norm() < a.r[i] + b.r[j];
      }
    }
    ASSERT_EQ(SpheresOverlap(a, box_a, b, box_b), any) << k;
    overlapping += any;
  }
  EXPECT_GT(overlapping, 400);
  EXPECT_LT(overlapping, 1600);
}

// A UR5-like arm of boxes and capsules: with or without the prefilter, the same verdicts.
TEST(SphereModelTest, PrefilterKeepsFclVerdictsOnAnArmAmongBoxes) {
  const auto chain = kinematics::SerialChain::Planar({0.4, 0.35, 0.2}, -kPi, kPi);
  std::vector<LinkGeometry> links;
  for (int i = 1; i <= 3; ++i) {
    LinkGeometry g{i, i == 2 ? Shape::Capsule(0.03, 0.3) : Shape::Box({0.35, 0.05, 0.05}),
                   Eigen::Isometry3d::Identity()};
    g.X_LG.translation() = Eigen::Vector3d(0.17, 0, 0);
    if (i == 2) g.X_LG.rotate(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitY()));
    links.push_back(g);
  }
  std::vector<Obstacle> obstacles;
  common::Rng rng(4);
  for (int b = 0; b < 8; ++b) {
    Obstacle o{"box", Shape::Box({rng.Uniform(0.05, 0.2), rng.Uniform(0.05, 0.2), 0.3}), {}};
    o.X_WG = Eigen::Isometry3d::Identity();
    o.X_WG.translation() = Eigen::Vector3d(rng.Uniform(-0.8, 0.8), rng.Uniform(-0.8, 0.8), 0);
    o.X_WG.rotate(Eigen::AngleAxisd(rng.Uniform(0, kPi), Eigen::Vector3d::UnitZ()));
    obstacles.push_back(o);
  }
  FclWorldOptions exact_options;
  exact_options.sphere_prefilter = false;
  auto exact =
      FclWorld::Create(chain, Eigen::Isometry3d::Identity(), links, obstacles, exact_options);
  auto spheres = FclWorld::Create(chain, Eigen::Isometry3d::Identity(), links, obstacles);
  ASSERT_TRUE(exact.ok() && spheres.ok());
  EXPECT_EQ((*exact)->num_spheres(), 0);
  EXPECT_GT((*spheres)->num_spheres(), 3);
  const int colliding = testing::CollidingWithTheSameVerdicts(**exact, **spheres, rng, 5000);
  EXPECT_GT(colliding, 500);
  EXPECT_EQ((*exact)->num_exact_checks(), 5000);
  EXPECT_LT((*spheres)->num_exact_checks(), 5000);
}

}  // namespace
}  // namespace taskseq::collision
