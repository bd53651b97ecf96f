#include "core/geometry/task_distance.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/common/random.h"

namespace taskseq::geometry {
namespace {

Pose RandomPose(common::Rng& rng) {
  Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
  return Pose(Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)),
              q.normalized());
}

// eq. (1)'s rotation term exactly as printed: acos((trace(R1^T R2) - 1) / 2), clamped.
double TraceFormula(const Pose& a, const Pose& b) {
  const Eigen::Matrix3d R =
      a.rotation().toRotationMatrix().transpose() * b.rotation().toRotationMatrix();
  return std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0));
}

TEST(TaskDistanceTest, RotationErrorEqualsTheTraceFormula) {
  common::Rng rng(1);
  for (int i = 0; i < 2000; ++i) {
    const Pose a = RandomPose(rng);
    const Pose b = RandomPose(rng);
    EXPECT_NEAR(RotationError(a, b), TraceFormula(a, b), 1e-7);
  }
}

TEST(TaskDistanceTest, SymmetricAndZeroOnEqualPoses) {
  common::Rng rng(2);
  for (int i = 0; i < 1000; ++i) {
    const Pose a = RandomPose(rng);
    const Pose b = RandomPose(rng);
    EXPECT_NEAR(TaskDistance(a, b, 0.3, false), TaskDistance(b, a, 0.3, false), 1e-12);
    EXPECT_EQ(TaskDistance(a, a, 0.3, false), 0.0);
  }
}

TEST(TaskDistanceTest, FiniteForOppositeRotations) {
  const Pose a;
  // Half turns about x: R1^T R2 has trace -1 exactly, where acos is at its edge.
  const Pose b(Eigen::Vector3d::Zero(), Eigen::Quaterniond(0, 1, 0, 0));
  const Pose c(Eigen::Vector3d::Zero(), Eigen::Quaterniond(0, 0, 1, 0));
  EXPECT_NEAR(RotationError(a, b), M_PI, 1e-12);
  EXPECT_NEAR(RotationError(b, c), M_PI, 1e-12);
  EXPECT_TRUE(std::isfinite(TaskDistance(a, b, 1.0, false)));
  // q and -q are the same rotation.
  const Pose d(Eigen::Vector3d::Zero(), Eigen::Quaterniond(-1, 0, 0, 0));
  EXPECT_EQ(RotationError(a, d), 0.0);
}

TEST(TaskDistanceTest, CombinesTermsAsEquationOne) {
  const Pose a;
  const Pose b(Eigen::Vector3d(3, 0, 0),
               Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitY())));
  EXPECT_NEAR(TaskDistance(a, b, 4.0, false), std::sqrt(9.0 + 4.0 * 4.0), 1e-12);
  EXPECT_NEAR(TaskDistance(a, b, 4.0, true), 3.0, 1e-12);
  EXPECT_NEAR(TaskDistance(a, b, 0.0, false), 3.0, 1e-12);
}

}  // namespace
}  // namespace taskseq::geometry
