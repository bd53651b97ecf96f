#include "core/kinematics/serial_chain.h"

#include <numbers>

#include <gtest/gtest.h>

#include "core/common/random.h"

namespace taskseq::kinematics {
namespace {

constexpr double kPi = std::numbers::pi;

// A chain with every kind of joint CalcLinkPoses tells apart: origins with and without
// rotation, axes along a frame axis (either sign), oblique, and off one by 1e-9 (its unit
// vector has a component of exactly 1), and a prismatic joint.
SerialChain MixedChain() {
  std::vector<ChainJoint> joints(7);
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitZ(),   -Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d::UnitX(),   Eigen::Vector3d(1, 2, -2) / 3.0,
                                  -Eigen::Vector3d::UnitZ(),  Eigen::Vector3d::UnitY(),
                                  Eigen::Vector3d(1e-9, 0, 1)};
  for (size_t i = 0; i < joints.size(); ++i) {
    ChainJoint& j = joints[i];
    j.name = "joint" + std::to_string(i);
    j.axis_J = axes[i];
    j.lower = -2 * kPi;
    j.upper = 2 * kPi;
    j.X_PJ.translation() = Eigen::Vector3d(0.1 * static_cast<double>(i), -0.05, 0.3);
    if (i % 2 == 1) j.X_PJ.linear() = Eigen::AngleAxisd(0.3 * (i + 1), axes[6 - i]).matrix();
  }
  joints[5].type = JointType::kPrismatic;
  joints[5].lower = -0.5;
  joints[5].upper = 0.5;
  Eigen::Isometry3d X_LT = Eigen::Isometry3d::Identity();
  X_LT.translation().z() = 0.1;
  return *SerialChain::Create(joints, X_LT);
}

// The poses as the chain defines them: X_WL[i + 1] = X_WL[i] X_PJ X_JL(q), full products.
std::vector<Eigen::Isometry3d> FullProducts(const SerialChain& chain, const Eigen::VectorXd& q,
                                            const Eigen::Isometry3d& X_WB) {
  std::vector<Eigen::Isometry3d> X_WL{X_WB};
  for (int i = 0; i < chain.dof(); ++i) {
    const ChainJoint& j = chain.joints()[i];
    X_WL.push_back(X_WL.back() * j.X_PJ * j.CalcMotion(q[i]));
  }
  return X_WL;
}

TEST(SerialChainTest, LinkPosesAreTheJointProductsBitForBit) {
  const SerialChain chain = MixedChain();
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() = Eigen::Vector3d(0.4, -0.2, 0.9);
  X_WB.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 0.6, 0.8)).matrix();
  common::Rng rng(3);
  std::vector<Eigen::Isometry3d> X_WL;
  for (int sample = 0; sample < 500; ++sample) {
    Eigen::VectorXd q(chain.dof());
    for (int i = 0; i < chain.dof(); ++i) {
      q[i] = rng.Uniform(chain.joints()[i].lower, chain.joints()[i].upper);
    }
    if (sample == 0) q.setZero();
    for (const Eigen::Isometry3d& base : {Eigen::Isometry3d::Identity(), X_WB}) {
      chain.CalcLinkPoses(q, base, X_WL);
      const std::vector<Eigen::Isometry3d> expected = FullProducts(chain, q, base);
      ASSERT_EQ(X_WL.size(), expected.size());
      for (size_t l = 0; l < X_WL.size(); ++l) {
        // Exact: a collision verdict or an IK step must not depend on how FK was multiplied.
        ASSERT_TRUE(X_WL[l].matrix() == expected[l].matrix())
            << "sample " << sample << " link " << l << "\n"
            << X_WL[l].matrix() - expected[l].matrix();
      }
    }
  }
}

TEST(SerialChainTest, ToolPoseIsTheLastLinkTimesTheToolFrame) {
  const SerialChain chain = MixedChain();
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(chain.dof(), 0.4);
  std::vector<Eigen::Isometry3d> X_BL;
  chain.CalcLinkPoses(q, X_BL);
  EXPECT_TRUE(X_BL.front().matrix() == Eigen::Matrix4d::Identity());
  EXPECT_TRUE(chain.CalcToolPose(q).matrix() == (X_BL.back() * chain.X_LT()).matrix());
}

}  // namespace
}  // namespace taskseq::kinematics
