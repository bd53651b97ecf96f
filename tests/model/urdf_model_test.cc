#include "core/model/urdf_model.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/collision/fcl_world.h"
#include "core/common/random.h"
#include "core/kinematics/ik_solver.h"
#include "tests/scratch_dir.h"

namespace taskseq::model {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const fs::path kRobots = fs::path(TASKSEQ_SOURCE_DIR) / "examples" / "robots";

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

RobotModel LoadOrDie(const std::string& robot, const std::string& file,
                     const UrdfOptions& options) {
  auto model = LoadUrdfFile(kRobots / robot / file, options);
  EXPECT_TRUE(model.ok()) << model.status();
  return *std::move(model);
}

double PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::max((a.translation() - b.translation()).norm(),
                  Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle());
}

// Every IK solution of the chain's own FK reaches the pose (by the chain's FK), and the
// configuration that made it is among them (closed forms). A discretised free joint may
// miss poses whose joint value falls between its steps: `min_solved` is the fraction
// that must be solved.
void ExpectIkRoundTrips(const kinematics::SerialChain& chain, const kinematics::IkSolver& ik,
                        int samples, double tolerance, bool expect_original,
                        double min_solved = 1.0) {
  int solved = 0;
  common::Rng rng(11);
  const kinematics::JointSpace& space = chain.joint_space();
  std::vector<Eigen::VectorXd> solutions;
  for (int s = 0; s < samples; ++s) {
    Eigen::VectorXd q(chain.dof());
    for (int i = 0; i < q.size(); ++i) {
      q[i] = rng.Uniform(std::max(space.lower()[i], -3.1), std::min(space.upper()[i], 3.1));
    }
    const Eigen::Isometry3d X = chain.CalcToolPose(q);
    solutions.clear();
    ik.Solve(X, false, solutions);
    if (min_solved == 1.0) {
      ASSERT_FALSE(solutions.empty()) << ik.description() << ", sample " << s;
    }
    solved += !solutions.empty();
    double nearest = 1e9;
    for (const Eigen::VectorXd& sol : solutions) {
      EXPECT_LE(PoseError(chain.CalcToolPose(sol), X), tolerance) << "sample " << s;
      nearest = std::min(nearest, space.Distance(sol, q));
    }
    if (expect_original) {
      EXPECT_LE(nearest, 1e-7) << "sample " << s;
    }
  }
  EXPECT_GE(solved, min_solved * samples) << ik.description();
}

TEST(UrdfModelTest, LoadsTheUr5WithMeshesAndSrdf) {
  UrdfOptions options;
  options.tip_link = "tool0";
  options.srdf_xml = ReadText(kRobots / "ur5" / "ur5.srdf");
  options.base_link = "base_link";
  const RobotModel model = LoadOrDie("ur5", "ur5.urdf", options);
  EXPECT_EQ(model.chain.dof(), 6);
  EXPECT_EQ(model.link_names.front(), "base_link");
  EXPECT_EQ(model.link_names.back(), "wrist_3_link");
  EXPECT_EQ(model.chain.joints()[0].name, "shoulder_pan_joint");
  EXPECT_NEAR(model.X_WB.translation().z(), 0.9144, 1e-12);
  EXPECT_GE(model.num_meshes, 10);
  EXPECT_GT(model.num_triangles, 10000);
  EXPECT_FALSE(model.disabled_pairs.empty());
  // The gripper and sensor ride on the last chain link.
  int on_last = 0;
  for (const auto& g : model.geometry) on_last += g.link == 6;
  EXPECT_GE(on_last, 5);
  auto ik = kinematics::MakeIkSolver(model.chain, {});
  ASSERT_TRUE(ik.ok()) << ik.status();
  EXPECT_EQ((*ik)->description(), "UR closed form");
  auto ur = kinematics::FitUrArm(model.chain);
  ASSERT_TRUE(ur.ok()) << ur.status();
  // The DH constants of SOURCES.md, derived from the URDF's joint origins.
  EXPECT_NEAR(ur->params.d1, 0.089159, 1e-9);
  EXPECT_NEAR(ur->params.a2, -0.425, 1e-9);
  EXPECT_NEAR(ur->params.a3, -0.39225, 1e-9);
  EXPECT_NEAR(ur->params.d4, 0.10915, 1e-9);
  EXPECT_NEAR(ur->params.d5, 0.09465, 1e-9);
  EXPECT_NEAR(ur->params.d6, 0.0823, 1e-9);
  ExpectIkRoundTrips(model.chain, **ik, 2000, 1e-9, true);
}

TEST(UrdfModelTest, LoadsTheKr5AsAnOpwArm) {
  UrdfOptions options;
  options.base_link = "base_link";
  options.tip_link = "palm";
  const RobotModel model = LoadOrDie("kr5", "kr5.urdf", options);
  EXPECT_EQ(model.chain.dof(), 6);
  EXPECT_EQ(model.num_meshes, 7);
  auto ik = kinematics::MakeIkSolver(model.chain, {});
  ASSERT_TRUE(ik.ok()) << ik.status();
  EXPECT_EQ((*ik)->description(), "OPW closed form");
  ExpectIkRoundTrips(model.chain, **ik, 2000, 1e-9, true);
  kinematics::IkChoice ur;
  ur.family = kinematics::IkFamily::kUr;
  auto forced = kinematics::MakeIkSolver(model.chain, ur);
  ASSERT_FALSE(forced.ok());
  EXPECT_THAT(forced.status().message(), HasSubstr("ik: not a UR arm"));
}

TEST(UrdfModelTest, LoadsThePandaWithAFreeJoint) {
  UrdfOptions options;
  options.tip_link = "panda_grasptarget";
  options.srdf_xml = ReadText(kRobots / "panda" / "panda.srdf");
  const RobotModel model = LoadOrDie("panda", "panda.urdf", options);
  EXPECT_EQ(model.chain.dof(), 7);
  EXPECT_EQ(model.num_meshes, 10);
  kinematics::IkChoice choice;
  choice.free_joint = "panda_joint7";
  choice.free_joint_step = 0.5;
  choice.numeric.starts = 8;
  auto ik = kinematics::MakeIkSolver(model.chain, choice);
  ASSERT_TRUE(ik.ok()) << ik.status();
  EXPECT_THAT((*ik)->description(), HasSubstr("panda_joint7 every 0.5 rad"));
  EXPECT_THAT((*ik)->description(), HasSubstr("numeric"));
  ExpectIkRoundTrips(model.chain, **ik, 40, 1e-9, false, 0.85);
}

TEST(UrdfModelTest, NumericIkSolvesTheUr5Too) {
  const RobotModel model = LoadOrDie("ur5", "ur5.urdf", {"base_link", "tool0", ""});
  kinematics::IkChoice choice;
  choice.family = kinematics::IkFamily::kNumeric;
  auto ik = kinematics::MakeIkSolver(model.chain, choice);
  ASSERT_TRUE(ik.ok());
  ExpectIkRoundTrips(model.chain, **ik, 100, 1e-9, false);
}

// The sphere pass keeps FCL's verdicts on a real arm: the UR5 with its meshes (a dozen
// gripper meshes on one link, sixteen spheres each) and as spheres alone (one sphere a
// geometry), its base off the origin, among boxes, cylinders, a capsule and a sphere, with
// its SRDF's self pairs. A configuration the spheres clear is free.
TEST(UrdfModelTest, TheSpherePassKeepsFclVerdictsOnBothUr5Models) {
  const std::string srdf = ReadText(kRobots / "ur5" / "ur5.srdf");
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translate(Eigen::Vector3d(0.1, -0.2, 0.3))
      .rotate(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  std::vector<collision::Obstacle> obstacles;
  common::Rng rng(23);
  for (int k = 0; k < 12; ++k) {
    const double size = rng.Uniform(0.05, 0.4);
    const collision::Shape shape =
        k % 4 == 0   ? collision::Shape::Box({size, rng.Uniform(0.05, 0.4), rng.Uniform(0.05, 0.4)})
        : k % 4 == 1 ? collision::Shape::Cylinder(size / 4, 2 * size)
        : k % 4 == 2 ? collision::Shape::Capsule(size / 4, size)
                     : collision::Shape::Sphere(size / 2);
    collision::Obstacle o{"o", shape, Eigen::Isometry3d::Identity()};
    o.X_WG
        .translate(
            Eigen::Vector3d(rng.Uniform(-0.9, 0.9), rng.Uniform(-0.9, 0.9), rng.Uniform(-0.3, 1.2)))
        .rotate(Eigen::AngleAxisd(rng.Uniform(0, 3), Eigen::Vector3d(1, 2, 3).normalized()));
    obstacles.push_back(o);
  }
  for (const char* file : {"ur5.urdf", "ur5_spherized.urdf"}) {
    const RobotModel model = LoadOrDie("ur5", file, {"base_link", "tool0", srdf});
    collision::FclWorldOptions exact_options;
    exact_options.disabled_pairs = model.disabled_pairs;
    exact_options.sphere_prefilter = false;
    collision::FclWorldOptions sphere_options = exact_options;
    sphere_options.sphere_prefilter = true;
    auto exact =
        collision::FclWorld::Create(model.chain, X_WB, model.geometry, obstacles, exact_options);
    auto spheres =
        collision::FclWorld::Create(model.chain, X_WB, model.geometry, obstacles, sphere_options);
    ASSERT_TRUE(exact.ok() && spheres.ok()) << file;
    ASSERT_GT((*spheres)->num_spheres(), 30) << file;
    ASSERT_GT((*spheres)->num_self_pairs(), 10) << file;
    int colliding = 0;
    int clear = 0;
    for (int k = 0; k < 3000; ++k) {
      Eigen::VectorXd q(6);
      for (int j = 0; j < 6; ++j) q[j] = rng.Uniform(-std::numbers::pi, std::numbers::pi);
      const bool free = (*exact)->IsFree(q);
      ASSERT_EQ((*spheres)->IsFree(q), free) << file << " q = " << q.transpose();
      colliding += !free;
      if ((*spheres)->SpheresClear(q)) {
        ASSERT_TRUE(free) << file << " q = " << q.transpose();
        ++clear;
      }
    }
    EXPECT_GT(colliding, 300) << file;
    // The meshes' spheres are looser: the base's and the upper arm's always meet (the SRDF
    // checks that pair), so there the hulls and meshes decide every configuration.
    if (std::string(file) == "ur5_spherized.urdf") {
      EXPECT_GT(clear, 300);
    }
    EXPECT_LT((*spheres)->num_exact_checks(), 3000) << file;
  }
}

class InlineModel : public ::testing::Test {
 protected:
  static std::string Urdf(const std::string& body) {
    return "<robot name='r'><link name='base'/>" + body + "</robot>";
  }
  static std::string Arm(const std::string& tip_geometry) {
    return Urdf(
        "<link name='l1'><collision><geometry><box size='0.1 0.1 0.5'/></geometry></collision>"
        "</link><joint name='j1' type='revolute'><parent link='base'/><child link='l1'/>"
        "<axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
        "<link name='tip'>" +
        tip_geometry +
        "</link><joint name='f' type='fixed'><parent link='l1'/><child link='tip'/>"
        "<origin xyz='0 0 0.5'/></joint>");
  }
  InMemoryMeshSource none_{std::map<std::string, std::string>{}};
};

TEST_F(InlineModel, ErrorsNameTheElement) {
  auto bad_xml = LoadUrdf("<robot name='r'><link name='a'>", none_, {});
  ASSERT_FALSE(bad_xml.ok());
  EXPECT_THAT(bad_xml.status().message(), HasSubstr("urdf: malformed"));

  auto no_tip = LoadUrdf(Arm(""), none_, {"", "flange", ""});
  ASSERT_FALSE(no_tip.ok());
  EXPECT_THAT(no_tip.status().message(), HasSubstr("tip_link: 'flange' is not a link"));

  auto not_below = LoadUrdf(Arm(""), none_, {"tip", "l1", ""});
  ASSERT_FALSE(not_below.ok());
  EXPECT_THAT(not_below.status().message(), HasSubstr("'l1' is not below base_link 'tip'"));

  auto missing_mesh =
      LoadUrdf(Arm("<collision><geometry><mesh filename='package://r/meshes/tip.stl'/></geometry>"
                   "</collision>"),
               none_, {"", "tip", ""});
  ASSERT_FALSE(missing_mesh.ok());
  EXPECT_EQ(missing_mesh.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(missing_mesh.status().message(),
              HasSubstr("link 'tip': collision[0]: mesh 'package://r/meshes/tip.stl'"));

  auto escape =
      LoadUrdf(Arm("<collision><geometry><mesh filename='package://r/../../etc/passwd'/></geometry>"
                   "</collision>"),
               none_, {"", "tip", ""});
  ASSERT_FALSE(escape.ok());
  EXPECT_THAT(escape.status().message(), HasSubstr("escapes the model root"));

  auto absolute =
      LoadUrdf(Arm("<collision><geometry><mesh filename='/etc/passwd'/></geometry></collision>"),
               none_, {"", "tip", ""});
  ASSERT_FALSE(absolute.ok());
  EXPECT_THAT(absolute.status().message(), HasSubstr("outside the model root"));

  auto garbage_mesh = LoadUrdf(
      Arm("<collision><geometry><mesh filename='m.stl'/></geometry></collision>"),
      InMemoryMeshSource(std::map<std::string, std::string>{{"m.stl", "not a mesh at all"}}),
      {"", "tip", ""});
  ASSERT_FALSE(garbage_mesh.ok());
  EXPECT_THAT(garbage_mesh.status().message(), HasSubstr("link 'tip': collision[0]: mesh 'm.stl'"));

  auto no_limit =
      LoadUrdf(Urdf("<link name='l1'/><joint name='j1' type='revolute'><parent link='base'/>"
                    "<child link='l1'/><axis xyz='0 0 1'/></joint>"),
               none_, {"", "l1", ""});
  EXPECT_FALSE(no_limit.ok());
}

// Not a tree, though urdfdom parses it: refused, and its shared_ptr cycle freed (LeakSanitizer
// checks that in the ASan build).
TEST_F(InlineModel, WhatIsNotATreeIsRefused) {
  // Found by fuzz_urdf: b is the child of a and of c, c the child of b. There is one root,
  // so urdfdom accepts it.
  const std::string urdf =
      "<robot name='r'><link name='a'/><link name='b'/><link name='c'/>"
      "<joint name='ab' type='fixed'><parent link='a'/><child link='b'/></joint>"
      "<joint name='bc' type='fixed'><parent link='b'/><child link='c'/></joint>"
      "<joint name='cb' type='fixed'><parent link='c'/><child link='b'/></joint></robot>";
  auto loaded = LoadUrdf(urdf, none_, {});
  ASSERT_FALSE(loaded.ok());
  EXPECT_THAT(loaded.status().message(),
              HasSubstr("urdf: link 'b' is the child of joints 'ab' and 'cb' (a URDF is a tree)"));
  EXPECT_FALSE(CollisionMeshUris(urdf).ok());
  // Also found by it: urdfdom rejects this one (eb has no parent), but only after linking b
  // and c into a cycle, which it then leaks; it is refused before urdfdom sees it.
  auto loop = LoadUrdf(
      "<robot name='r'><link name='a'/><link name='b'/><link name='c'/>"
      "<joint name='eb' type='fixed'><child link='b'/></joint>"
      "<joint name='bc' type='fixed'><parent link='b'/><child link='c'/></joint>"
      "<joint name='cb' type='fixed'><parent link='c'/><child link='b'/></joint></robot>",
      none_, {});
  ASSERT_FALSE(loop.ok());
  EXPECT_THAT(loop.status().message(), HasSubstr("is in a loop of joints (a URDF is a tree)"));
}

TEST_F(InlineModel, JointTypesAndFixedJointsFoldIntoTheChain) {
  const std::string urdf = Urdf(
      "<link name='rail'/><joint name='slide' type='prismatic'><parent link='base'/>"
      "<child link='rail'/><axis xyz='1 0 0'/><limit lower='-0.5' upper='1.5' effort='1' "
      "velocity='1'/></joint>"
      "<link name='bracket'/><joint name='mount' type='fixed'><parent link='rail'/>"
      "<child link='bracket'/><origin xyz='0 0 0.3' rpy='0 0 1.5707963267948966'/></joint>"
      "<link name='spindle'/><joint name='spin' type='continuous'><parent link='bracket'/>"
      "<child link='spindle'/><axis xyz='0 0 1'/></joint>"
      "<link name='flange'/><joint name='f' type='fixed'><parent link='spindle'/>"
      "<child link='flange'/><origin xyz='0.2 0 0'/></joint>");
  auto model = LoadUrdf(urdf, none_, {"", "flange", ""});
  ASSERT_TRUE(model.ok()) << model.status();
  ASSERT_EQ(model->chain.dof(), 2);
  EXPECT_EQ(model->chain.joints()[0].type, kinematics::JointType::kPrismatic);
  EXPECT_EQ(model->chain.joints()[1].type, kinematics::JointType::kContinuous);
  EXPECT_DOUBLE_EQ(model->chain.joint_space().upper()[0], 1.5);
  // slide 0.4 m, spin 90 degrees: the flange is 0.2 m along the bracket's rotated x.
  const Eigen::Isometry3d X = model->chain.CalcToolPose(Eigen::Vector2d(0.4, M_PI / 2));
  EXPECT_NEAR(X.translation().x(), 0.4 - 0.2, 1e-12);
  EXPECT_NEAR(X.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(X.translation().z(), 0.3, 1e-12);
}

TEST_F(InlineModel, SymlinksOutOfTheRootAreRefused) {
  const ScratchDir dir;
  fs::create_directories(dir / "model");
  {
    std::ofstream secret(dir / "secret.stl");
    secret << "solid x\nendsolid x\n";
  }
  fs::create_symlink(dir / "secret.stl", dir / "model" / "m.stl");
  const DirectoryMeshSource source(dir / "model");
  auto file = source.Read("package://m.stl");
  ASSERT_FALSE(file.ok());
  EXPECT_THAT(file.status().message(), HasSubstr("outside the model root"));
}

TEST_F(InlineModel, MeshTrianglesAreBoundedOverTheWholeRobot) {
  // A binary STL of 20,000 triangles (a fan around the origin), used by 50 collision
  // elements: 1,000,000 triangles to check, just within kMaxRobotTriangles; 51 are over.
  constexpr uint32_t kTriangles = 20'000;
  std::string stl(80, '\0');
  stl.append(reinterpret_cast<const char*>(&kTriangles), 4);
  for (uint32_t i = 0; i < kTriangles; ++i) {
    const float a = 0.001f * static_cast<float>(i);
    const float b = a + 0.001f;
    const float facet[12] = {0,           0,           1, 0,           0,           0,
                             std::cos(a), std::sin(a), 0, std::cos(b), std::sin(b), 0};
    stl.append(reinterpret_cast<const char*>(facet), sizeof(facet));
    stl.append(2, '\0');
  }
  const InMemoryMeshSource upload(std::map<std::string, std::string>{{"fan.stl", stl}});
  const auto tip_with = [](int copies) {
    std::string tip;
    for (int i = 0; i < copies; ++i) {
      tip += "<collision><geometry><mesh filename='fan.stl'/></geometry></collision>";
    }
    return tip;
  };
  auto within = LoadUrdf(Arm(tip_with(50)), upload, {"", "tip", ""});
  ASSERT_TRUE(within.ok()) << within.status();
  EXPECT_EQ(within->num_triangles, 1'000'000);
  EXPECT_EQ(within->num_meshes, 1);  // Read and parsed once.
  const auto over = LoadUrdf(Arm(tip_with(51)), upload, {"", "tip", ""});
  EXPECT_EQ(over.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(over.status().message(), HasSubstr("more than 1000000 triangles"));
  EXPECT_THAT(over.status().message(), HasSubstr("link 'tip'"));
}

TEST_F(InlineModel, UploadedMeshesResolveByPackagePath) {
  // An ASCII STL tetrahedron.
  const std::string stl =
      "solid t\n"
      "facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
      "endfacet\nfacet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 0 0 1\nvertex 1 0 0\n"
      "endloop\nendfacet\nfacet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 1 0\n"
      "vertex 0 0 1\nendloop\nendfacet\nfacet normal 1 1 1\nouter loop\nvertex 1 0 0\n"
      "vertex 0 0 1\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
  const InMemoryMeshSource upload(std::map<std::string, std::string>{{"meshes/tip.stl", stl}});
  auto model =
      LoadUrdf(Arm("<collision><geometry><mesh filename='package://my_robot/meshes/tip.stl' "
                   "scale='2 2 2'/></geometry></collision>"),
               upload, {"", "tip", ""});
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ(model->num_meshes, 1);
  EXPECT_EQ(model->num_triangles, 4);
  ASSERT_EQ(model->geometry.size(), 2u);
  // Both geometries ride on chain link 1; the tip's sits 0.5 m up.
  for (const auto& g : model->geometry) EXPECT_EQ(g.link, 1);
  EXPECT_NEAR(model->geometry[1].X_LG.translation().z(), 0.5, 1e-12);
  double max_x = 0;
  for (const auto& v : model->geometry[1].shape.mesh->vertices) max_x = std::max(max_x, v.x());
  EXPECT_DOUBLE_EQ(max_x, 2.0);
  // Each corner is stored once, though the file gives it once per facet, with its normal.
  const collision::TriangleMesh& mesh = *model->geometry[1].shape.mesh;
  EXPECT_EQ(mesh.vertices.size(), 4u);
  for (const auto& t : mesh.triangles) {
    EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
  }
}

}  // namespace
}  // namespace taskseq::model
