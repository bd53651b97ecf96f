#include "core/kinematics/numeric_ik.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "core/common/random.h"

namespace taskseq::kinematics {

namespace {

// A seed from the target's bytes, so a target always gets the same starts.
uint64_t TargetSeed(const Eigen::Isometry3d& X, uint64_t seed) {
  uint64_t h = seed;
  const double* data = X.matrix().data();
  for (int i = 0; i < 16; ++i) {
    uint64_t bits = 0;
    std::memcpy(&bits, &data[i], sizeof(bits));
    h = common::SplitMix64(h ^ bits);
  }
  return h;
}

}  // namespace

NumericIk::NumericIk(SerialChain chain, NumericIkOptions options)
    : chain_(std::move(chain)), options_(options) {}

bool NumericIk::Descend(const Eigen::Isometry3d& X_BT, bool position_only,
                        Eigen::VectorXd& q) const {
  const int n = chain_.dof();
  const int rows = position_only ? 3 : 6;
  const JointSpace& space = chain_.joint_space();
  const Eigen::VectorXd lo = space.lower();
  const Eigen::VectorXd hi = space.upper();
  std::vector<Eigen::Isometry3d> X_BL;
  Eigen::MatrixXd J(rows, n);
  const auto error = [&](const Eigen::VectorXd& at, Eigen::VectorXd& e) {
    chain_.CalcLinkPoses(at, X_BL);
    const Eigen::Isometry3d X = X_BL.back() * chain_.X_LT();
    e.resize(rows);
    e.head<3>() = X_BT.translation() - X.translation();
    if (!position_only) {
      const Eigen::AngleAxisd aa(X_BT.linear() * X.linear().transpose());
      e.tail<3>() = aa.angle() * aa.axis();
    }
  };
  const auto clamp = [&](Eigen::VectorXd& at) {
    for (int i = 0; i < n; ++i) {
      if (space.joints()[i].type != JointType::kContinuous) at[i] = std::clamp(at[i], lo[i], hi[i]);
    }
  };
  Eigen::VectorXd e;
  Eigen::VectorXd e_try;
  error(q, e);
  // Levenberg-Marquardt: the damping grows when a step fails and shrinks when it succeeds.
  double damping = 1e-2;
  for (int it = 0; it < options_.max_iterations; ++it) {
    if (e.head<3>().norm() < options_.tolerance &&
        (position_only || e.tail<3>().norm() < options_.tolerance)) {
      return true;
    }
    const Eigen::Vector3d p = (X_BL.back() * chain_.X_LT()).translation();
    for (int i = 0; i < n; ++i) {
      const ChainJoint& j = chain_.joints()[i];
      const Eigen::Isometry3d X_BJ = X_BL[i] * j.X_PJ;
      const Eigen::Vector3d w = X_BJ.linear() * j.axis_J;
      if (j.type == JointType::kPrismatic) {
        J.block<3, 1>(0, i) = w;
        if (!position_only) J.block<3, 1>(3, i).setZero();
      } else {
        J.block<3, 1>(0, i) = w.cross(p - X_BJ.translation());
        if (!position_only) J.block<3, 1>(3, i) = w;
      }
    }
    const Eigen::MatrixXd JJt = J * J.transpose();
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      const Eigen::MatrixXd A = JJt + damping * Eigen::MatrixXd::Identity(rows, rows);
      Eigen::VectorXd dq = J.transpose() * A.ldlt().solve(e);
      const double step = dq.norm();
      if (!std::isfinite(step)) return false;
      if (step > 0.5) dq *= 0.5 / step;
      Eigen::VectorXd q_try = q + dq;
      clamp(q_try);
      error(q_try, e_try);
      if (e_try.norm() < e.norm()) {
        q = std::move(q_try);
        e = e_try;
        damping = std::max(damping / 4, 1e-12);
        improved = true;
      } else {
        damping *= 8;
      }
    }
    if (!improved) return false;  // A local minimum that is not a solution.
    error(q, e);                  // Refreshes X_BL at q for the next Jacobian.
  }
  return e.head<3>().norm() < options_.tolerance &&
         (position_only || e.tail<3>().norm() < options_.tolerance);
}

void NumericIk::Solve(const Eigen::Isometry3d& X_BT, bool position_only,
                      std::vector<Eigen::VectorXd>& out) const {
  const JointSpace& space = chain_.joint_space();
  const Eigen::VectorXd lo = space.lower();
  const Eigen::VectorXd hi = space.upper();
  common::Rng rng(TargetSeed(X_BT, options_.seed));
  const size_t first = out.size();
  for (int s = 0; s < options_.starts; ++s) {
    Eigen::VectorXd q(chain_.dof());
    for (int i = 0; i < q.size(); ++i) {
      q[i] = rng.Uniform(std::max(lo[i], -std::numbers::pi), std::min(hi[i], std::numbers::pi));
    }
    if (!Descend(X_BT, position_only, q)) continue;
    for (int i = 0; i < q.size(); ++i) {
      if (space.joints()[i].type != JointType::kPrismatic) q[i] = WrapToPi(q[i]);
    }
    const bool duplicate = std::any_of(out.begin() + first, out.end(), [&](const auto& other) {
      return space.Distance(q, other) < options_.duplicate_distance;
    });
    if (!duplicate) out.push_back(q);
  }
}

}  // namespace taskseq::kinematics
