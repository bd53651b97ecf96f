#include "core/refine/path_validation.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "core/collision/checkers.h"
#include "core/collision/motion_checker.h"
#include "core/common/random.h"
#include "core/kinematics/joint_space.h"

namespace taskseq::refine {
namespace {

// Free everywhere; remembers every configuration it was asked about (one thread only).
class RecordingChecker final : public collision::ConfigurationChecker {
 public:
  bool IsFree(const Eigen::VectorXd& q) const override {
    CountCheck();
    asked_.push_back(q);
    return true;
  }
  // The configurations asked about since the last call, sorted.
  std::vector<Eigen::VectorXd> TakeAsked() const {
    std::vector<Eigen::VectorXd> asked;
    asked.swap(asked_);
    std::sort(asked.begin(), asked.end(), [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
      return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end());
    });
    return asked;
  }

 private:
  mutable std::vector<Eigen::VectorXd> asked_;
};

// `asked` without repeats (within rounding), in order.
std::vector<Eigen::VectorXd> Distinct(const std::vector<Eigen::VectorXd>& asked) {
  std::vector<Eigen::VectorXd> distinct;
  for (const Eigen::VectorXd& q : asked) {
    if (distinct.empty() || (distinct.back() - q).norm() > 1e-12) distinct.push_back(q);
  }
  return distinct;
}

TEST(PathValidationTest, DensifiedPiecesAreCheckedAtTheConfigurationsTheirSegmentIsChecked) {
  // A path validated segment by segment and output densified must be free at the samples a
  // check of the output takes: they are the samples the validation took.
  const kinematics::JointSpace space = kinematics::JointSpace::Symmetric(6, 6.0);
  const RecordingChecker checker;
  const collision::MotionChecker fine(space, checker, 0.001);
  common::Rng rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::VectorXd q_a(6), direction(6);
    for (int i = 0; i < 6; ++i) q_a[i] = rng.Uniform(-1.0, 1.0);
    for (int i = 0; i < 6; ++i) direction[i] = rng.Uniform(-1.0, 1.0);
    // Lengths of 2 to 34 pieces: 3, 5, 7 ... pieces of a segment would not nest.
    const Eigen::VectorXd q_b = q_a + rng.Uniform(0.06, 1.7) * direction.normalized();
    ASSERT_TRUE(fine.IsFree(q_a, q_b));
    const std::vector<Eigen::VectorXd> whole = Distinct(checker.TakeAsked());
    const std::vector<Eigen::VectorXd> dense = Densify({q_a, q_b}, space, 0.05);
    ASSERT_GT(dense.size(), 2u);
    for (size_t i = 1; i < dense.size(); ++i) {
      EXPECT_LE(space.Distance(dense[i - 1], dense[i]), 0.05 + 1e-12);
      ASSERT_TRUE(fine.IsFree(dense[i - 1], dense[i]));
    }
    const std::vector<Eigen::VectorXd> pieces = Distinct(checker.TakeAsked());
    ASSERT_EQ(pieces.size(), whole.size())
        << "trial " << trial << ", " << dense.size() - 1 << " pieces";
    for (size_t k = 0; k < whole.size(); ++k) {
      EXPECT_LT((pieces[k] - whole[k]).norm(), 1e-12) << "trial " << trial << ", sample " << k;
    }
  }
}

TEST(PathValidationTest, DensifyKeepsCornersAndShortSegments) {
  const kinematics::JointSpace space = kinematics::JointSpace::Symmetric(2, 3.0);
  const std::vector<Eigen::VectorXd> path = {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.01, 0),
                                             Eigen::Vector2d(0.01, 0.3)};
  const std::vector<Eigen::VectorXd> dense = Densify(path, space, 0.05);
  ASSERT_EQ(dense.size(), 2u + 8u);  // 0.3 / 0.05 = 6 pieces, as 8
  EXPECT_EQ(dense[0], path[0]);
  EXPECT_EQ(dense[1], path[1]);
  EXPECT_EQ(dense.back(), path[2]);
  EXPECT_NEAR(space.PathLength(dense), space.PathLength(path), 1e-12);
}

}  // namespace
}  // namespace taskseq::refine
