#include "core/geometry/pose.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace taskseq::geometry {
namespace {

TEST(PoseTest, FromQuaternionNormalisesWithinTolerance) {
  const double s = 1.0 + 5e-4;
  const auto X = Pose::FromQuaternion(1, 2, 3, 0, 0, 0, s);
  ASSERT_TRUE(X.ok()) << X.status();
  EXPECT_NEAR(X->rotation().norm(), 1.0, 1e-15);
  EXPECT_EQ(X->translation(), Eigen::Vector3d(1, 2, 3));
}

TEST(PoseTest, RejectsUnnormalisedQuaternionNamingTheField) {
  const auto X = Pose::FromQuaternion(0, 0, 0, 0, 0, 0, 1.01, "tasks[3].pose");
  ASSERT_FALSE(X.ok());
  EXPECT_EQ(X.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(X.status().message().find("tasks[3].pose.orientation"), std::string::npos);
  const auto zero = Pose::FromQuaternion(0, 0, 0, 0, 0, 0, 0, "tasks[0].pose");
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.status().message().find("norm is 0"), std::string::npos);
}

TEST(PoseTest, RejectsNonFiniteNumbers) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(Pose::FromQuaternion(nan, 0, 0, 0, 0, 0, 1).ok());
  EXPECT_FALSE(Pose::FromQuaternion(0, 0, inf, 0, 0, 0, 1).ok());
  const auto X = Pose::FromQuaternion(0, 0, 0, nan, 0, 0, 1, "tasks[7].pose");
  ASSERT_FALSE(X.ok());
  EXPECT_NE(X.status().message().find("tasks[7].pose.orientation.x"), std::string::npos);
}

TEST(PoseTest, CompositionAndInverse) {
  const Pose X_AB(Eigen::Vector3d(1, 0, 0),
                  Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())));
  const Pose X_BC = Pose::FromTranslation(Eigen::Vector3d(1, 0, 0));
  const Pose X_AC = X_AB * X_BC;
  EXPECT_TRUE(X_AC.translation().isApprox(Eigen::Vector3d(1, 1, 0), 1e-12));
  const Pose I = X_AC * X_AC.Inverse();
  EXPECT_NEAR(I.translation().norm(), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(I.rotation().w()), 1.0, 1e-12);
  EXPECT_TRUE((X_AB * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(1, 1, 0), 1e-12));
  EXPECT_TRUE(X_AC.ToIsometry().isApprox(X_AB.ToIsometry() * X_BC.ToIsometry(), 1e-12));
  EXPECT_TRUE(Pose::FromIsometry(X_AC.ToIsometry()).ToIsometry().isApprox(X_AC.ToIsometry()));
}

}  // namespace
}  // namespace taskseq::geometry
