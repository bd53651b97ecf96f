#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "core/common/random.h"
#include "core/kinematics/axis_geometry.h"
#include "core/kinematics/joint_space.h"
#include "core/kinematics/opw_arm.h"
#include "core/kinematics/ur_arm.h"

namespace taskseq::kinematics {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
constexpr double kPi = std::numbers::pi;

double PoseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::max((a.translation() - b.translation()).norm(),
                  Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle());
}

double AngleDistance(const Vector6d& a, const Vector6d& b) {
  double d = 0;
  for (int i = 0; i < 6; ++i) d = std::max(d, std::abs(WrapToPi(a[i] - b[i])));
  return d;
}

// Published sets (shared/data/robots/SOURCES.md).
OpwArm Kr6R700() {
  OpwArm arm;
  arm.params = {0.025, -0.035, 0.0, 0.400, 0.315, 0.365, 0.080};
  arm.offsets = {0, -kPi / 2, 0, 0, 0, 0};
  arm.signs = {-1, 1, 1, -1, 1, -1};
  return arm;
}

OpwArm Irb2400() {
  OpwArm arm;
  arm.params = {0.100, -0.135, 0.0, 0.615, 0.705, 0.755, 0.085};
  arm.offsets = {0, 0, -kPi / 2, 0, 0, 0};
  return arm;
}

UrArm Ur5() {
  UrArm arm;
  arm.params = {0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823};
  return arm;
}

TEST(OpwArmTest, Kr6ForwardKinematicsMatchesThePublishedValue) {
  const Eigen::Isometry3d X = CalcOpwToolPose(Kr6R700(), Vector6d::Constant(0.2));
  EXPECT_NEAR(X.translation().x(), 0.7341169, 1e-7);
  EXPECT_NEAR(X.translation().y(), -0.1520347, 1e-7);
  EXPECT_NEAR(X.translation().z(), 0.182639, 1e-6);
}

template <typename Arm, typename Fk, typename Ik>
void ExpectRoundTrips(const Arm& arm, Fk fk, Ik ik, int samples, int& eight) {
  common::Rng rng(7);
  Ik6Solutions solutions;
  eight = 0;
  for (int s = 0; s < samples; ++s) {
    Vector6d q;
    for (int i = 0; i < 6; ++i) q[i] = rng.Uniform(-kPi, kPi);
    const Eigen::Isometry3d X = fk(arm, q);
    ik(arm, X, solutions);
    ASSERT_FALSE(solutions.empty()) << "sample " << s;
    double nearest = 1e9;
    for (const Vector6d& sol : solutions) {
      EXPECT_LE(PoseError(fk(arm, sol), X), 1e-9) << "sample " << s;
      nearest = std::min(nearest, AngleDistance(sol, q));
    }
    EXPECT_LE(nearest, 1e-7) << "sample " << s << ": q itself is not among the solutions";
    if (solutions.size() == 8) ++eight;
  }
}

TEST(OpwArmTest, RoundTripsOnRandomConfigurations) {
  for (const OpwArm& arm : {Kr6R700(), Irb2400()}) {
    int eight = 0;
    ExpectRoundTrips(arm, CalcOpwToolPose, SolveOpwIk, 3000, eight);
    EXPECT_GT(eight, 1000);  // Generic poses inside the reach of every branch.
  }
}

TEST(OpwArmTest, EightDistinctSolutionsForAGenericPose) {
  const OpwArm arm = Irb2400();
  const Vector6d q(0.3, 0.2, -0.4, 0.5, 0.7, -0.2);
  Ik6Solutions solutions;
  SolveOpwIk(arm, CalcOpwToolPose(arm, q), solutions);
  ASSERT_EQ(solutions.size(), 8u);
  for (size_t a = 0; a < solutions.size(); ++a) {
    for (size_t b = a + 1; b < solutions.size(); ++b) {
      EXPECT_GT(AngleDistance(solutions[a], solutions[b]), 1e-3);
    }
  }
}

TEST(OpwArmTest, WristSingularityGivesValidSolutions) {
  const OpwArm arm = Irb2400();
  Vector6d q(0.3, 0.2, -0.4, 0.5, 0.0, -0.2);  // Model joint 5 at zero: axes 4 and 6 align.
  const Eigen::Isometry3d X = CalcOpwToolPose(arm, q);
  Ik6Solutions solutions;
  SolveOpwIk(arm, X, solutions);
  ASSERT_FALSE(solutions.empty());
  for (const Vector6d& s : solutions) EXPECT_LE(PoseError(CalcOpwToolPose(arm, s), X), 1e-9);
}

TEST(OpwArmTest, OutOfReachHasNoSolution) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(5, 0, 0.5);
  Ik6Solutions solutions;
  SolveOpwIk(Irb2400(), X, solutions);
  EXPECT_TRUE(solutions.empty());
}

// The OPW geometry as a chain in its own frames, with a tilted base, flipped axes and
// joint offsets, as a URDF may describe it.
SerialChain OpwAsChain(const OpwParameters& p, bool scramble) {
  const Eigen::Vector3d points[6] = {{0, 0, 0},
                                     {p.a1, 0, p.c1},
                                     {p.a1, 0, p.c1 + p.c2},
                                     {p.a1 + p.a2, p.b, p.c1 + p.c2},
                                     {p.a1 + p.a2, p.b, p.c1 + p.c2 + p.c3},
                                     {p.a1 + p.a2, p.b, p.c1 + p.c2 + p.c3}};
  const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                   Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                   Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  const double flip[6] = {1, 1, -1, -1, 1, 1};
  const double offset[6] = {0.3, -kPi / 2, 0.2, 0.1, -0.4, 0.7};
  std::vector<ChainJoint> joints;
  Eigen::Isometry3d X_WprevL = Eigen::Isometry3d::Identity();
  if (scramble) X_WprevL.linear() = RotX(0.3) * RotY(-0.2);
  Eigen::Isometry3d X_base = X_WprevL;
  for (int i = 0; i < 6; ++i) {
    ChainJoint j;
    j.name = absl::StrCat("j", i + 1);
    j.lower = -kPi;
    j.upper = kPi;
    Eigen::Isometry3d X_WJ = X_base;
    X_WJ.translation() = X_base * points[i];
    if (scramble)
      X_WJ.linear() = X_base.linear() * Eigen::AngleAxisd(offset[i], axes[i]).toRotationMatrix();
    j.X_PJ = X_WprevL.inverse() * X_WJ;
    j.axis_J = (scramble ? flip[i] : 1.0) * axes[i];
    X_WprevL = X_WJ;
    joints.push_back(j);
  }
  Eigen::Isometry3d X_LT = Eigen::Isometry3d::Identity();
  X_LT.translation() =
      X_WprevL.inverse() * (X_base * Eigen::Vector3d(p.a1 + p.a2, p.b, p.c1 + p.c2 + p.c3 + p.c4)) -
      Eigen::Vector3d::Zero();
  auto chain = SerialChain::Create(joints, X_LT);
  EXPECT_TRUE(chain.ok());
  return *chain;
}

TEST(OpwArmTest, FitRecoversTheParametersOfAChain) {
  const OpwParameters p = Irb2400().params;
  for (bool scramble : {false, true}) {
    const SerialChain chain = OpwAsChain(p, scramble);
    auto arm = FitOpwArm(chain);
    ASSERT_TRUE(arm.ok()) << arm.status();
    EXPECT_NEAR(arm->params.a1, p.a1, 1e-12);
    EXPECT_NEAR(arm->params.a2, p.a2, 1e-12);
    EXPECT_NEAR(arm->params.b, p.b, 1e-12);
    EXPECT_NEAR(arm->params.c1, p.c1, 1e-12);
    EXPECT_NEAR(arm->params.c2, p.c2, 1e-12);
    EXPECT_NEAR(arm->params.c3, p.c3, 1e-12);
    EXPECT_NEAR(arm->params.c4, p.c4, 1e-12);
    // IK through the fitted model reaches poses of the chain's own FK.
    common::Rng rng(3);
    Ik6Solutions solutions;
    for (int s = 0; s < 500; ++s) {
      Eigen::VectorXd q(6);
      for (int i = 0; i < 6; ++i) q[i] = rng.Uniform(-kPi, kPi);
      const Eigen::Isometry3d X = chain.CalcToolPose(q);
      SolveOpwIk(*arm, X, solutions);
      ASSERT_FALSE(solutions.empty());
      for (const Vector6d& sol : solutions) {
        EXPECT_LE(PoseError(chain.CalcToolPose(Eigen::VectorXd(sol)), X), 1e-9);
      }
    }
  }
}

TEST(OpwArmTest, FitRejectsOtherArms) {
  SerialChain planar = SerialChain::Planar({1, 1, 1}, -kPi, kPi);
  auto arm = FitOpwArm(planar);
  ASSERT_FALSE(arm.ok());
  EXPECT_NE(arm.status().message().find("3 joints"), std::string::npos);
  // A UR5 is not OPW: its wrist is not spherical.
  std::vector<ChainJoint> joints;
  const UrParameters u = Ur5().params;
  const double d[6] = {u.d1, 0, 0, u.d4, u.d5, u.d6};
  const double a[6] = {0, u.a2, u.a3, 0, 0, 0};
  const double alpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  Eigen::Isometry3d X_prev = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    ChainJoint j;
    j.name = absl::StrCat("j", i);
    j.lower = -kPi;
    j.upper = kPi;
    j.X_PJ = X_prev;
    joints.push_back(j);
    X_prev = Eigen::Isometry3d::Identity();
    X_prev.translation() = Eigen::Vector3d(a[i], 0, d[i]);
    X_prev.linear() = RotX(alpha[i]);
  }
  auto ur_chain = SerialChain::Create(joints, X_prev);
  ASSERT_TRUE(ur_chain.ok());
  auto not_opw = FitOpwArm(*ur_chain);
  EXPECT_FALSE(not_opw.ok());
  auto ur = FitUrArm(*ur_chain);
  ASSERT_TRUE(ur.ok()) << ur.status();
  EXPECT_NEAR(ur->params.d1, u.d1, 1e-12);
  EXPECT_NEAR(ur->params.a2, u.a2, 1e-12);
  EXPECT_NEAR(ur->params.a3, u.a3, 1e-12);
  EXPECT_NEAR(ur->params.d4, u.d4, 1e-12);
  EXPECT_NEAR(ur->params.d5, u.d5, 1e-12);
  EXPECT_NEAR(ur->params.d6, u.d6, 1e-12);
  for (double o : ur->offsets) EXPECT_NEAR(o, 0.0, 1e-12);
}

TEST(UrArmTest, RoundTripsOnRandomConfigurations) {
  int eight = 0;
  ExpectRoundTrips(Ur5(), CalcUrToolPose, SolveUrIk, 3000, eight);
  EXPECT_GT(eight, 2000);
}

TEST(UrArmTest, EightDistinctSolutionsForAGenericPose) {
  const UrArm arm = Ur5();
  const Vector6d q(0.3, -1.2, 1.4, -0.5, 0.9, 0.4);
  Ik6Solutions solutions;
  SolveUrIk(arm, CalcUrToolPose(arm, q), solutions);
  ASSERT_EQ(solutions.size(), 8u);
  for (size_t a = 0; a < solutions.size(); ++a) {
    for (size_t b = a + 1; b < solutions.size(); ++b) {
      EXPECT_GT(AngleDistance(solutions[a], solutions[b]), 1e-3);
    }
  }
}

TEST(UrArmTest, WristSingularityGivesValidSolutions) {
  const UrArm arm = Ur5();
  const Vector6d q(0.3, -1.2, 1.4, -0.5, 0.0, 0.4);  // Joint 5 at zero: axes 4 and 6 parallel.
  const Eigen::Isometry3d X = CalcUrToolPose(arm, q);
  Ik6Solutions solutions;
  SolveUrIk(arm, X, solutions);
  ASSERT_FALSE(solutions.empty());
  for (const Vector6d& s : solutions) EXPECT_LE(PoseError(CalcUrToolPose(arm, s), X), 1e-9);
}

TEST(UrArmTest, OutOfReachHasNoSolution) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(3, 0, 0.5);
  Ik6Solutions solutions;
  SolveUrIk(Ur5(), X, solutions);
  EXPECT_TRUE(solutions.empty());
}

}  // namespace
}  // namespace taskseq::kinematics
