#include "core/sequencing/torus_lift.h"

#include <numbers>

#include <gtest/gtest.h>

namespace taskseq::sequencing {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::VectorXd Q(double a, double b) { return Eigen::Vector2d(a, b); }

// A dense path from q_a along `step` per waypoint, `n` steps, wrapped as the torus stores it.
std::vector<Eigen::VectorXd> Dense(const Eigen::VectorXd& q_a, const Eigen::VectorXd& step, int n) {
  std::vector<Eigen::VectorXd> path;
  for (int k = 0; k <= n; ++k) {
    Eigen::VectorXd q = q_a + k * step;
    q[0] = kinematics::WrapToPi(q[0]);
    path.push_back(q);
  }
  return path;
}

// Two stops 3.0 and 3.28 (across pi, stored as -3.0): there and back the short way, or back
// the long way round (winding once).
SequencingResult TwoStops(bool back_the_long_way) {
  SequencingResult r;
  const Eigen::VectorXd a = Q(3.0, 0.0);
  const Eigen::VectorXd b = Q(kinematics::WrapToPi(3.0 + 0.2832), 0.1);
  r.stops = {{"a", 0, a}, {"b", 1, b}};
  Leg there;
  there.path = Dense(a, Q(0.2832 / 10, 0.01), 10);
  Leg back;
  back.from = 1;
  back.to = 0;
  back.path = back_the_long_way ? Dense(b, Q((2 * kPi - 0.2832) / 60, -0.1 / 60), 60)
                                : Dense(b, Q(-0.2832 / 10, -0.01), 10);
  r.legs = {there, back};
  return r;
}

TEST(TorusLiftTest, OnlyJointsWiderThanTwoPiBecomeContinuous) {
  EXPECT_FALSE(TorusSpace(kinematics::JointSpace::Symmetric(2, kPi)).has_value());
  auto mixed =
      kinematics::JointSpace::Create({{"a", kinematics::JointType::kRevolute, -2 * kPi, 2 * kPi},
                                      {"b", kinematics::JointType::kRevolute, -kPi, kPi}});
  const auto torus = TorusSpace(*mixed);
  ASSERT_TRUE(torus.has_value());
  EXPECT_EQ(torus->joints()[0].type, kinematics::JointType::kContinuous);
  EXPECT_EQ(torus->joints()[1].type, kinematics::JointType::kRevolute);
}

TEST(TorusLiftTest, WindowsAreTwoPiWideInsideTheLimitsAndHoldTheirCentre) {
  const auto limits = kinematics::JointSpace::Symmetric(2, 2 * kPi);
  const kinematics::JointSpace middle = WindowSpace(limits, std::nullopt);
  EXPECT_NEAR(middle.joints()[0].lower, -kPi, 1e-12);
  EXPECT_NEAR(middle.joints()[0].upper, kPi, 1e-12);
  const kinematics::JointSpace near_limit = WindowSpace(limits, Q(6.0, -1.0));
  EXPECT_NEAR(near_limit.joints()[0].upper, 2 * kPi, 1e-12);
  EXPECT_NEAR(near_limit.joints()[0].lower, 0.0, 1e-12);
  EXPECT_TRUE(near_limit.Contains(Q(6.0, -1.0)));
  // A centre the middle window holds keeps it: the +-pi job's space is among the window's.
  const kinematics::JointSpace held = WindowSpace(limits, Q(1.0, -1.57));
  EXPECT_NEAR(held.joints()[0].lower, -kPi, 1e-12);
  EXPECT_NEAR(held.joints()[1].upper, kPi, 1e-12);
}

TEST(TorusLiftTest, ATourAcrossTheCutLiftsWithItsCostAndInsideTheLimits) {
  const auto limits = kinematics::JointSpace::Symmetric(2, 2 * kPi);
  SequencingResult r = TwoStops(false);
  ASSERT_TRUE(LiftIntoLimits(limits, std::nullopt, r));
  EXPECT_NEAR(kinematics::WrapToPi(r.stops[0].q[0]), 3.0, 1e-12);  // A copy of the first stop,
  // and the second where the motion takes it: across pi, not back round to the wrapped value.
  EXPECT_NEAR(r.stops[1].q[0] - r.stops[0].q[0], 0.2832, 1e-12);
  for (const Leg& leg : r.legs) {
    for (const Eigen::VectorXd& q : leg.path) EXPECT_TRUE(limits.Contains(q));
  }
  EXPECT_NEAR(r.cost, 2 * std::hypot(0.2832, 0.1), 1e-9);
}

TEST(TorusLiftTest, HomeKeepsItsOwnCopy) {
  const auto limits = kinematics::JointSpace::Symmetric(2, 2 * kPi);
  SequencingResult r = TwoStops(false);
  const Eigen::VectorXd home = Q(3.0 - 2 * kPi, 0.0);
  ASSERT_TRUE(LiftIntoLimits(limits, home, r));
  EXPECT_EQ(r.stops[0].q, home);
  EXPECT_NEAR(r.stops[1].q[0], 3.2832 - 2 * kPi, 1e-12);
  EXPECT_EQ(r.legs.back().path.back(), home);
}

TEST(TorusLiftTest, ATourThatWindsRoundAJointDoesNotLift) {
  const auto limits = kinematics::JointSpace::Symmetric(2, 2 * kPi);
  SequencingResult r = TwoStops(true);
  const SequencingResult before = r;
  EXPECT_FALSE(LiftIntoLimits(limits, std::nullopt, r));
  EXPECT_EQ(r.stops[1].q, before.stops[1].q);
}

}  // namespace
}  // namespace taskseq::sequencing
