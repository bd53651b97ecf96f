#include "core/kinematics/planar_arm.h"

#include <numbers>

#include <gtest/gtest.h>

#include "core/common/random.h"

namespace taskseq::kinematics {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(PlanarArmTest, RejectsBadLinks) {
  EXPECT_FALSE(PlanarArm::Create({}).ok());
  EXPECT_FALSE(PlanarArm::Create({1.0, -1.0}).ok());
  EXPECT_FALSE(PlanarArm::Create({1.0, NAN}).ok());
}

TEST(PlanarArmTest, ForwardKinematicsOfKnownConfigurations) {
  const PlanarArm arm = *PlanarArm::Create({2.0, 2.0});
  Eigen::VectorXd q(2);
  q << kPi / 2, -kPi / 2;
  const PlanarToolPose X = arm.CalcToolPose(q);
  EXPECT_TRUE(X.p_BT.isApprox(Eigen::Vector2d(2, 2), 1e-12));
  EXPECT_NEAR(X.phi_BT, 0.0, 1e-12);
  const auto points = arm.CalcJointPositions(q);
  ASSERT_EQ(points.size(), 3u);
  EXPECT_TRUE(points[1].isApprox(Eigen::Vector2d(0, 2), 1e-12));
}

TEST(PlanarArmTest, TwoLinkRoundTripOnRandomTargets) {
  const PlanarArm arm = *PlanarArm::Create({2.0, 1.3});
  common::Rng rng(17);
  int solved = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const Eigen::Vector2d target(rng.Uniform(-3.4, 3.4), rng.Uniform(-3.4, 3.4));
    const double r = target.norm();
    const IkSolutions ik = arm.SolvePosition(target);
    if (r > 3.3 || r < 0.7) {
      EXPECT_FALSE(ik.reachable());
      EXPECT_FALSE(ik.reason.empty());
      continue;
    }
    ASSERT_EQ(ik.solutions.size(), 2u) << "r = " << r;
    EXPECT_GT((ik.solutions[0] - ik.solutions[1]).norm(), 1e-9);
    for (const auto& q : ik.solutions) {
      EXPECT_LT((arm.CalcToolPose(q).p_BT - target).norm(), 1e-9);
      EXPECT_GE(q.minCoeff(), -kPi);
      EXPECT_LT(q.maxCoeff(), kPi);
    }
    ++solved;
  }
  EXPECT_GT(solved, 2000);
}

TEST(PlanarArmTest, TwoLinkCountsAtAndBeyondTheBoundary) {
  const PlanarArm arm = *PlanarArm::Create({2.0, 1.0});
  // Outer boundary: arm straight, one solution.
  IkSolutions ik = arm.SolvePosition(Eigen::Vector2d(3.0, 0.0));
  ASSERT_EQ(ik.solutions.size(), 1u);
  EXPECT_LT((arm.CalcToolPose(ik.solutions[0]).p_BT - Eigen::Vector2d(3, 0)).norm(), 1e-12);
  // Inner boundary: arm folded, one solution.
  ik = arm.SolvePosition(Eigen::Vector2d(0.0, 1.0));
  ASSERT_EQ(ik.solutions.size(), 1u);
  EXPECT_LT((arm.CalcToolPose(ik.solutions[0]).p_BT - Eigen::Vector2d(0, 1)).norm(), 1e-12);
  // Beyond either: none, with a reason.
  ik = arm.SolvePosition(Eigen::Vector2d(3.0 + 1e-6, 0.0));
  EXPECT_FALSE(ik.reachable());
  EXPECT_NE(ik.reason.find("beyond the reach"), std::string::npos);
  ik = arm.SolvePosition(Eigen::Vector2d(0.5, 0.0));
  EXPECT_FALSE(ik.reachable());
  EXPECT_NE(ik.reason.find("inside"), std::string::npos);
  // Equal links at the base: a continuum, reported, not solved.
  const PlanarArm equal = *PlanarArm::Create({2.0, 2.0});
  EXPECT_FALSE(equal.SolvePosition(Eigen::Vector2d::Zero()).reachable());
  EXPECT_FALSE(arm.SolvePosition(Eigen::Vector2d(NAN, 0)).reachable());
  EXPECT_FALSE(arm.SolvePose(Eigen::Vector2d(1, 0), 0.0).reachable());  // wrong dof
}

TEST(PlanarArmTest, ThreeLinkRoundTripWithOrientation) {
  const PlanarArm arm = *PlanarArm::Create({1.5, 1.0, 0.5});
  common::Rng rng(23);
  int solved = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const Eigen::Vector2d target(rng.Uniform(-3, 3), rng.Uniform(-3, 3));
    const double phi = rng.Uniform(-kPi, kPi);
    const IkSolutions ik = arm.SolvePose(target, phi);
    if (!ik.reachable()) {
      EXPECT_NE(ik.reason.find("wrist point"), std::string::npos);
      continue;
    }
    EXPECT_LE(ik.solutions.size(), 2u);
    for (const auto& q : ik.solutions) {
      const PlanarToolPose X = arm.CalcToolPose(q);
      EXPECT_LT((X.p_BT - target).norm(), 1e-9);
      EXPECT_NEAR(std::remainder(X.phi_BT - phi, 2 * kPi), 0.0, 1e-9);
    }
    solved += ik.solutions.size() == 2;
  }
  EXPECT_GT(solved, 1000);
}

}  // namespace
}  // namespace taskseq::kinematics
