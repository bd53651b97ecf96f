#include "core/kinematics/torus_copies.h"

#include <numbers>

#include <gtest/gtest.h>

#include "core/common/random.h"
#include "core/kinematics/planar_arm.h"

namespace taskseq::kinematics {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::VectorXd Vec(std::initializer_list<double> v) {
  Eigen::VectorXd q(v.size());
  int i = 0;
  for (double x : v) q[i++] = x;
  return q;
}

TEST(TorusCopiesTest, CountsForSymmetricLimits) {
  // One copy per joint inside +-pi (the interval is closed, so -pi has two: -pi and pi).
  EXPECT_EQ(TorusCopies(JointSpace::Symmetric(2, kPi), Vec({0.5, -1.0})).size(), 1u);
  EXPECT_EQ(TorusCopies(JointSpace::Symmetric(1, kPi), Vec({-kPi})).size(), 2u);
  // +-2pi: two copies per joint, four in all.
  EXPECT_EQ(TorusCopies(JointSpace::Symmetric(2, 2 * kPi), Vec({0.5, -1.0})).size(), 4u);
  // +-3pi: three copies per joint.
  EXPECT_EQ(TorusCopies(JointSpace::Symmetric(1, 3 * kPi), Vec({0.5})).size(), 3u);
  EXPECT_EQ(TorusCopies(JointSpace::Symmetric(3, 3 * kPi), Vec({0.5, 1, 2})).size(), 27u);
  // The input's own winding does not matter: it is wrapped first.
  EXPECT_EQ(TorusCopies(JointSpace::Symmetric(1, 2 * kPi), Vec({0.5 + 4 * kPi})).size(), 2u);
}

TEST(TorusCopiesTest, AsymmetricAndContinuousAndOutside) {
  const auto space = JointSpace::Create({{"a", JointType::kRevolute, 0.0, 5.5},
                                         {"b", JointType::kContinuous, 0, 0},
                                         {"c", JointType::kPrismatic, 0.0, 0.2}});
  ASSERT_TRUE(space.ok());
  // a in [0, 5.5]: 1 -> {1}, as 1 + 2pi > 5.5; -1 -> {2pi - 1}.
  auto copies = TorusCopies(*space, Vec({1.0, 7.0, 0.1}));
  ASSERT_EQ(copies.size(), 1u);
  EXPECT_NEAR(copies[0][1], 7.0 - 2 * kPi, 1e-12);
  copies = TorusCopies(*space, Vec({-1.0, 0.0, 0.1}));
  ASSERT_EQ(copies.size(), 1u);
  EXPECT_NEAR(copies[0][0], 2 * kPi - 1.0, 1e-12);
  // Prismatic out of its limits: no copy at all.
  EXPECT_TRUE(TorusCopies(*space, Vec({1.0, 0.0, 0.3})).empty());
  // A narrow window that no shift reaches.
  const auto narrow = JointSpace::Create({{"a", JointType::kRevolute, 1.0, 1.5}});
  EXPECT_TRUE(TorusCopies(*narrow, Vec({2.0})).empty());
  // On the limit within tolerance: kept and clamped.
  copies = TorusCopies(*narrow, Vec({1.5 + 5e-10}));
  ASSERT_EQ(copies.size(), 1u);
  EXPECT_EQ(copies[0][0], 1.5);
}

TEST(TorusCopiesTest, TheCountIsHowManyCopiesThereAre) {
  const auto space = JointSpace::Create({{"a", JointType::kRevolute, -4 * kPi, 4 * kPi},
                                         {"b", JointType::kContinuous, 0, 0},
                                         {"c", JointType::kRevolute, -1.0, 2 * kPi},
                                         {"d", JointType::kPrismatic, 0.0, 1.0}});
  ASSERT_TRUE(space.ok());
  common::Rng rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q =
        Vec({rng.Uniform(-12, 12), rng.Uniform(-4, 4), rng.Uniform(-2, 7), rng.Uniform(-0.5, 1.5)});
    EXPECT_EQ(TorusCopyCount(*space, q), static_cast<double>(TorusCopies(*space, q).size()));
  }
}

TEST(TorusCopiesTest, EveryCopyHasTheSameForwardKinematics) {
  const PlanarArm arm = *PlanarArm::Create({1.0, 0.7, 0.4});
  const JointSpace space = JointSpace::Symmetric(3, 2 * kPi);
  common::Rng rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = Vec({rng.Uniform(-6, 6), rng.Uniform(-6, 6), rng.Uniform(-6, 6)});
    const auto copies = TorusCopies(space, q);
    ASSERT_EQ(copies.size(), 8u);
    const PlanarToolPose ref = arm.CalcToolPose(q);
    for (const auto& c : copies) {
      ASSERT_TRUE(space.Contains(c));
      const PlanarToolPose p = arm.CalcToolPose(c);
      EXPECT_LT((p.p_BT - ref.p_BT).norm(), 1e-12);
      EXPECT_NEAR(std::remainder(p.phi_BT - ref.phi_BT, 2 * kPi), 0.0, 1e-12);
    }
  }
}

}  // namespace
}  // namespace taskseq::kinematics
