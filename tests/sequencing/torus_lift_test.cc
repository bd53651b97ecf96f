#include "core/sequencing/torus_lift.h"

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/termination.h"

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

// A planner for tours that do not wind: it must not be asked.
absl::StatusOr<std::vector<Eigen::VectorXd>> NoPlan(int leg, const Eigen::VectorXd& /*q_from*/,
                                                    const Eigen::VectorXd& /*q_to*/) {
  ADD_FAILURE() << "leg " << leg << " planned";
  return absl::NotFoundError("no plan");
}

// The lifted tour is one closed motion inside the limits, through its stops.
void ExpectClosedInside(const kinematics::JointSpace& limits, const SequencingResult& r) {
  double cost = 0.0;
  for (size_t l = 0; l < r.legs.size(); ++l) {
    const Leg& leg = r.legs[l];
    EXPECT_EQ(leg.path.front(), r.stops[l].q);
    EXPECT_LT((leg.path.back() - r.legs[(l + 1) % r.legs.size()].path.front()).norm(), 1e-9);
    for (const Eigen::VectorXd& q : leg.path) EXPECT_TRUE(limits.Contains(q)) << q.transpose();
    cost += leg.cost;
  }
  EXPECT_NEAR(r.cost, cost, 1e-9);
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

// Joint 0 folds the arm onto itself near +-pi: every configuration there collides.
class FoldsAtPi final : public collision::ConfigurationChecker {
 public:
  bool IsFree(const Eigen::VectorXd& q) const override {
    CountCheck();
    return std::abs(kinematics::WrapToPi(q[0])) < 3.0;
  }
};

TEST(TorusLiftTest, AWindowSeamWhereNothingIsFreeIsAWallAndTheTorusKeepsThatJointCut) {
  const auto limits =
      *kinematics::JointSpace::Create({{"a", kinematics::JointType::kRevolute, -2 * kPi, 2 * kPi},
                                       {"b", kinematics::JointType::kRevolute, -2 * kPi, 2 * kPi},
                                       {"c", kinematics::JointType::kRevolute, -kPi, kPi}});
  const kinematics::JointSpace window = WindowSpace(limits, std::nullopt);
  const FoldsAtPi checker;
  const common::Termination never;
  const std::vector<bool> walled = *WalledSeams(limits, window, checker, 7, never);
  // Joint 1's seam is free wherever joint 0 is (95 % of it); joint 2 has no copies to cut.
  EXPECT_EQ(walled, (std::vector<bool>{true, false, false}));
  EXPECT_EQ(*WalledSeams(limits, window, checker, 7, never), walled);  // deterministic
  const auto torus = TorusSpace(limits, window, walled);
  ASSERT_TRUE(torus.has_value());
  EXPECT_EQ(torus->joints()[0].type, kinematics::JointType::kRevolute);
  EXPECT_NEAR(torus->joints()[0].lower, -kPi, 1e-12);
  EXPECT_NEAR(torus->joints()[0].upper, kPi, 1e-12);
  EXPECT_EQ(torus->joints()[1].type, kinematics::JointType::kContinuous);
  // Every wide joint walled leaves no torus.
  EXPECT_FALSE(TorusSpace(limits, window, {true, true, false}).has_value());
}

// Every configuration collides, and the stop is cancelled at the tenth check.
class CancelsAtTenthCheck final : public collision::ConfigurationChecker {
 public:
  explicit CancelsAtTenthCheck(const common::Termination& stop) : stop_(stop) {}
  bool IsFree(const Eigen::VectorXd& /*q*/) const override {
    CountCheck();
    if (num_checks() == 10) stop_.Cancel();
    return false;
  }

 private:
  common::Termination stop_;
};

TEST(TorusLiftTest, AWalledSeamTestStopsAtTheDrawAfterACancel) {
  const auto limits = kinematics::JointSpace::Symmetric(6, 2 * kPi);
  const common::Termination stop;
  const CancelsAtTenthCheck checker(stop);
  const auto walled = WalledSeams(limits, WindowSpace(limits, std::nullopt), checker, 7, stop);
  EXPECT_TRUE(absl::IsCancelled(walled.status())) << walled.status();
  EXPECT_EQ(checker.num_checks(), 10);  // of the 1,200 six walled joints would take
}

TEST(TorusLiftTest, ALegOfACutJointLiftsTheWayItWentNotTheShortWayRound) {
  // Joint 0 is cut at +-pi, joint 1 wraps: the leg from 3.0 to -3.0 on joint 0 goes through
  // 0 (6 rad), and so does its lift, where the short way round (0.28 rad) crosses the wall.
  const auto limits = kinematics::JointSpace::Symmetric(2, 2 * kPi);
  const auto torus = TorusSpace(limits, WindowSpace(limits, std::nullopt), {true, false});
  ASSERT_TRUE(torus.has_value());
  SequencingResult r;
  const Eigen::VectorXd a = Q(3.0, 0.0);
  const Eigen::VectorXd b = Q(-3.0, 0.1);
  r.stops = {{"a", 0, a}, {"b", 1, b}};
  Leg there;
  there.path = {a, b};
  Leg back;
  back.from = 1;
  back.to = 0;
  back.path = {b, a};
  r.legs = {there, back};
  ASSERT_TRUE(*LiftIntoLimits(limits, *torus, std::nullopt, NoPlan, 4, r));
  EXPECT_NEAR(r.stops[1].q[0] - r.stops[0].q[0], -6.0, 1e-12);
  ExpectClosedInside(limits, r);
  EXPECT_NEAR(r.cost, 2 * std::hypot(6.0, 0.1), 1e-9);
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
  ASSERT_TRUE(*LiftIntoLimits(limits, *TorusSpace(limits), std::nullopt, NoPlan, 4, r));
  EXPECT_NEAR(kinematics::WrapToPi(r.stops[0].q[0]), 3.0, 1e-12);  // A copy of the first stop,
  // and the second where the motion takes it: across pi, not back round to the wrapped value.
  EXPECT_NEAR(r.stops[1].q[0] - r.stops[0].q[0], 0.2832, 1e-12);
  ExpectClosedInside(limits, r);
  EXPECT_NEAR(r.cost, 2 * std::hypot(0.2832, 0.1), 1e-9);
}

TEST(TorusLiftTest, HomeKeepsItsOwnCopy) {
  const auto limits = kinematics::JointSpace::Symmetric(2, 2 * kPi);
  SequencingResult r = TwoStops(false);
  const Eigen::VectorXd home = Q(3.0 - 2 * kPi, 0.0);
  ASSERT_TRUE(*LiftIntoLimits(limits, *TorusSpace(limits), home, NoPlan, 4, r));
  EXPECT_EQ(r.stops[0].q, home);
  EXPECT_NEAR(r.stops[1].q[0], 3.2832 - 2 * kPi, 1e-12);
  EXPECT_EQ(r.legs.back().path.back(), home);
}

// A planner that draws the straight motion, recording which legs it was asked for.
struct StraightPlanner {
  std::vector<int> asked;
  absl::StatusOr<std::vector<Eigen::VectorXd>> operator()(int leg, const Eigen::VectorXd& q_from,
                                                          const Eigen::VectorXd& q_to) {
    asked.push_back(leg);
    return std::vector<Eigen::VectorXd>{q_from, q_to};
  }
};

TEST(TorusLiftTest, AWindingTourClosesWithTheLegWhoseLongWayIsCheapestPlannedThatWay) {
  // Back from b the long way round the torus winds once; sent the other way, that leg is the
  // short way back, so it is the only one planned.
  const auto limits = kinematics::JointSpace::Symmetric(2, 2 * kPi);
  SequencingResult r = TwoStops(true);
  StraightPlanner planner;
  ASSERT_TRUE(*LiftIntoLimits(limits, *TorusSpace(limits), std::nullopt, std::ref(planner), 4, r));
  EXPECT_EQ(planner.asked, std::vector<int>{1});
  ExpectClosedInside(limits, r);
  EXPECT_NEAR(r.cost, 2 * std::hypot(0.2832, 0.1), 1e-9);
}

TEST(TorusLiftTest, ALongWayPlannedDearerThanAnotherLegsBoundSendsThatLegToo) {
  const auto limits = kinematics::JointSpace::Symmetric(2, 2 * kPi);
  SequencingResult r = TwoStops(true);
  std::vector<int> asked;
  const LegPlanner planner = [&](int leg, const Eigen::VectorXd& q_from,
                                 const Eigen::VectorXd& q_to) {
    asked.push_back(leg);
    if (leg == 0) return absl::StatusOr<std::vector<Eigen::VectorXd>>({q_from, q_to});
    // Leg 1's way is blocked: its plan detours 10 rad out and back on joint 1.
    const Eigen::VectorXd out = Q(q_from[0], 5.0);
    return absl::StatusOr<std::vector<Eigen::VectorXd>>({q_from, out, q_to});
  };
  ASSERT_TRUE(*LiftIntoLimits(limits, *TorusSpace(limits), std::nullopt, planner, 4, r));
  EXPECT_EQ(asked, (std::vector<int>{1, 0}));
  ExpectClosedInside(limits, r);
  // Both legs round the long way: there on leg 0, back on leg 1 as the torus had it.
  EXPECT_NEAR(r.cost, 2 * std::hypot(2 * kPi - 0.2832, 0.1), 1e-9);
}

TEST(TorusLiftTest, AWindingTourPlansNoLegWhoseBoundLeavesItNoCheaperThanTheTourToBeat) {
  const auto limits = kinematics::JointSpace::Symmetric(2, 2 * kPi);
  SequencingResult r = TwoStops(true);
  r.cost = 1.0;
  StraightPlanner planner;
  // Leg 1 back the short way is the cheapest long way round, at least hypot(0.2832, 0.1).
  EXPECT_FALSE(
      *LiftIntoLimits(limits, *TorusSpace(limits), std::nullopt, std::ref(planner), 4, r, 1.2));
  EXPECT_TRUE(planner.asked.empty());
  ASSERT_TRUE(
      *LiftIntoLimits(limits, *TorusSpace(limits), std::nullopt, std::ref(planner), 4, r, 1.4));
  EXPECT_EQ(planner.asked, std::vector<int>{1});
}

TEST(TorusLiftTest, ALiftedTourIsBoundedByItsLegsTheShortWayAndTheCheapestLongWayBack) {
  const auto torus = TorusSpace(kinematics::JointSpace::Symmetric(2, 2 * kPi));
  ASSERT_TRUE(torus.has_value());
  // Round joint 0 in three steps of 2pi/3 (the second across pi): one turn, so one leg goes
  // back the long way, 4pi/3 instead of 2pi/3.
  const double third = 2 * kPi / 3;
  const std::vector<Eigen::VectorXd> round = {Q(0.0, 0.5), Q(third, 0.5), Q(-third, 0.5)};
  EXPECT_NEAR(LiftedTourBound(*torus, round), 2 * kPi + third, 1e-9);
  // There and back: no turn, the legs the short way.
  const std::vector<Eigen::VectorXd> back = {Q(3.0, 0.0), Q(-3.0, 0.4), Q(3.1, 0.4)};
  const double there = std::hypot(2 * kPi - 6.0, 0.4);
  const double on = 2 * kPi - 6.1;
  const double home = 0.1;
  EXPECT_NEAR(LiftedTourBound(*torus, back), there + on + std::hypot(home, 0.4), 1e-9);
  EXPECT_EQ(LiftedTourBound(*torus, {Q(1.0, 1.0)}), 0.0);
}

TEST(TorusLiftTest, AWindingTourNoLegOfWhichCanBePlannedTheLongWayDoesNotLift) {
  const auto limits = kinematics::JointSpace::Symmetric(2, 2 * kPi);
  SequencingResult r = TwoStops(true);
  const SequencingResult before = r;
  int asked = 0;
  const LegPlanner blocked = [&](int, const Eigen::VectorXd&, const Eigen::VectorXd&) {
    ++asked;
    return absl::StatusOr<std::vector<Eigen::VectorXd>>(absl::NotFoundError("blocked"));
  };
  EXPECT_FALSE(*LiftIntoLimits(limits, *TorusSpace(limits), std::nullopt, blocked, 4, r));
  EXPECT_EQ(asked, 2);
  EXPECT_EQ(r.stops[1].q, before.stops[1].q);
  EXPECT_EQ(r.legs[1].path, before.legs[1].path);
  // A stop while planning is returned.
  const LegPlanner cancelled = [](int, const Eigen::VectorXd&, const Eigen::VectorXd&) {
    return absl::StatusOr<std::vector<Eigen::VectorXd>>(absl::CancelledError("stop"));
  };
  EXPECT_TRUE(absl::IsCancelled(
      LiftIntoLimits(limits, *TorusSpace(limits), std::nullopt, cancelled, 4, r).status()));
}

}  // namespace
}  // namespace taskseq::sequencing
