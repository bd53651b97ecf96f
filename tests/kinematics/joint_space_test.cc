#include "core/kinematics/joint_space.h"

#include <numbers>

#include <gtest/gtest.h>

namespace taskseq::kinematics {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(JointSpaceTest, WrapToPiIsHalfOpen) {
  EXPECT_DOUBLE_EQ(WrapToPi(kPi), -kPi);
  EXPECT_DOUBLE_EQ(WrapToPi(-kPi), -kPi);
  EXPECT_NEAR(WrapToPi(3 * kPi + 0.5), -kPi + 0.5, 1e-12);
  EXPECT_NEAR(WrapToPi(-7.0), -7.0 + 2 * kPi, 1e-12);
  for (double x = -20; x < 20; x += 0.013) {
    const double w = WrapToPi(x);
    ASSERT_GE(w, -kPi);
    ASSERT_LT(w, kPi);
    ASSERT_NEAR(std::remainder(x - w, 2 * kPi), 0.0, 1e-9);
  }
}

TEST(JointSpaceTest, RejectsBadLimitsNamingTheJoint) {
  auto s =
      JointSpace::Create({{"a", JointType::kRevolute, -1, 1}, {"b", JointType::kRevolute, 2, 1}});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.status().message().find("joint_limits[1]: lower 2 > upper 1"), std::string::npos);
  EXPECT_FALSE(JointSpace::Create({{"a", JointType::kRevolute, -1, NAN}}).ok());
  EXPECT_FALSE(JointSpace::Create({}).ok());
}

TEST(JointSpaceTest, LimitsAreBoundedInMagnitudeAndARevoluteJointToFourTurns) {
  // +-1e5 once made 31,831 copies per joint; +-1e308 made the copy loop never end.
  for (const double limit : {1e3, 1e5, 1e308}) {
    const auto s = JointSpace::Create({{"a", JointType::kRevolute, -limit, limit}});
    ASSERT_FALSE(s.ok()) << limit;
    EXPECT_NE(s.status().message().find("joint_limits[0]: limits must be within +-100"),
              std::string::npos)
        << s.status();
  }
  const auto wide = JointSpace::Create({{"a", JointType::kRevolute, -50, 50}});
  ASSERT_FALSE(wide.ok());
  EXPECT_NE(wide.status().message().find("more than a revolute joint may turn"), std::string::npos);
  EXPECT_TRUE(JointSpace::Create({{"a", JointType::kRevolute, -4 * kPi, 4 * kPi}}).ok());
  EXPECT_TRUE(JointSpace::Create({{"a", JointType::kPrismatic, -50, 50}}).ok());
}

TEST(JointSpaceTest, DistanceIsEuclideanOnLimitedAndWrappedOnContinuousJoints) {
  const auto space = JointSpace::Create(
      {{"a", JointType::kRevolute, -2 * kPi, 2 * kPi}, {"b", JointType::kContinuous, 0, 0}});
  ASSERT_TRUE(space.ok());
  Eigen::VectorXd q_a(2), q_b(2);
  q_a << -3.0, -3.0;
  q_b << 3.0, 3.0;
  // Limited joint: 6 rad; continuous: the short way, 2pi - 6.
  EXPECT_NEAR(space->Distance(q_a, q_b), std::hypot(6.0, 2 * kPi - 6.0), 1e-12);
  const Eigen::VectorXd mid = space->Interpolate(q_a, q_b, 0.5);
  EXPECT_NEAR(mid[0], 0.0, 1e-12);
  EXPECT_NEAR(std::abs(mid[1]), kPi, 1e-12);
  EXPECT_NEAR(space->Distance(q_a, q_a), 0.0, 0.0);
}

TEST(JointSpaceTest, ContainsExplainsWhy) {
  const JointSpace space = JointSpace::Symmetric(2, kPi);
  Eigen::VectorXd q(2);
  q << 0.0, 3.5;
  EXPECT_FALSE(space.Contains(q));
  EXPECT_NE(space.WhyOutside(q).find("q[1] = 3.5"), std::string::npos);
  q << kPi + 1e-10, 0.0;
  EXPECT_TRUE(space.Contains(q));
  EXPECT_EQ(space.WhyOutside(q), "");
  EXPECT_FALSE(space.Contains(Eigen::VectorXd::Zero(3)));
}

}  // namespace
}  // namespace taskseq::kinematics
