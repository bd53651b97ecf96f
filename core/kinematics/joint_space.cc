#include "core/kinematics/joint_space.h"

#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"

namespace taskseq::kinematics {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}  // namespace

double WrapToPi(double angle) {
  double wrapped = std::fmod(angle + kPi, kTwoPi);
  if (wrapped < 0.0) wrapped += kTwoPi;
  wrapped -= kPi;
  // fmod can round to exactly +pi; the interval is half-open.
  return wrapped >= kPi ? wrapped - kTwoPi : wrapped;
}

absl::StatusOr<JointSpace> JointSpace::Create(std::vector<JointLimit> joints,
                                              absl::string_view field) {
  if (joints.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ": no joints"));
  for (size_t i = 0; i < joints.size(); ++i) {
    const JointLimit& j = joints[i];
    if (j.type == JointType::kContinuous) continue;
    if (!std::isfinite(j.lower) || !std::isfinite(j.upper)) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, "[", i, "]: limits must be finite (", j.lower, ", ", j.upper, ")"));
    }
    if (j.lower > j.upper) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, "[", i, "]: lower ", j.lower, " > upper ", j.upper));
    }
    if (std::abs(j.lower) > kMaxJointLimit || std::abs(j.upper) > kMaxJointLimit) {
      return absl::InvalidArgumentError(absl::StrCat(field, "[", i, "]: limits must be within +-",
                                                     kMaxJointLimit, " (rad or m)"));
    }
    if (j.type == JointType::kRevolute && j.upper - j.lower > kMaxRevoluteRange) {
      return absl::InvalidArgumentError(absl::StrCat(
          field, "[", i, "]: ", j.upper - j.lower,
          " rad between the limits, more than a revolute joint may turn (4 turns, 8pi rad); "
          "a joint that turns without end is continuous"));
    }
  }
  return JointSpace(std::move(joints));
}

JointSpace JointSpace::Symmetric(int dof, double limit) {
  TASKSEQ_DEMAND(dof > 0 && limit >= 0.0);
  std::vector<JointLimit> joints(dof);
  for (int i = 0; i < dof; ++i) {
    joints[i] = {absl::StrCat("joint", i + 1), JointType::kRevolute, -limit, limit};
  }
  return JointSpace(std::move(joints));
}

Eigen::VectorXd JointSpace::Difference(const Eigen::VectorXd& q_a,
                                       const Eigen::VectorXd& q_b) const {
  TASKSEQ_ASSERT(q_a.size() == dof() && q_b.size() == dof());
  Eigen::VectorXd delta = q_b - q_a;
  for (int i = 0; i < dof(); ++i) {
    if (joints_[i].type == JointType::kContinuous) delta[i] = WrapToPi(delta[i]);
  }
  return delta;
}

double JointSpace::Distance(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b) const {
  return Difference(q_a, q_b).norm();
}

double JointSpace::PathLength(const std::vector<Eigen::VectorXd>& path) const {
  double length = 0.0;
  for (size_t i = 1; i < path.size(); ++i) length += Distance(path[i - 1], path[i]);
  return length;
}

Eigen::VectorXd JointSpace::Interpolate(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b,
                                        double t) const {
  Eigen::VectorXd q = q_a + t * Difference(q_a, q_b);
  return Normalize(q);
}

bool JointSpace::Contains(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != dof()) return false;
  for (int i = 0; i < dof(); ++i) {
    if (!std::isfinite(q[i])) return false;
    if (joints_[i].type == JointType::kContinuous) continue;
    if (q[i] < joints_[i].lower - tolerance || q[i] > joints_[i].upper + tolerance) return false;
  }
  return true;
}

std::string JointSpace::WhyOutside(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != dof()) return absl::StrCat("has ", q.size(), " values, expected ", dof());
  for (int i = 0; i < dof(); ++i) {
    if (!std::isfinite(q[i])) return absl::StrCat("q[", i, "] is not finite");
    if (joints_[i].type == JointType::kContinuous) continue;
    if (q[i] < joints_[i].lower - tolerance || q[i] > joints_[i].upper + tolerance) {
      return absl::StrCat("q[", i, "] = ", q[i], " is outside [", joints_[i].lower, ", ",
                          joints_[i].upper, "]");
    }
  }
  return "";
}

Eigen::VectorXd JointSpace::Normalize(const Eigen::VectorXd& q) const {
  Eigen::VectorXd out = q;
  NormalizeInPlace(out);
  return out;
}

void JointSpace::NormalizeInPlace(Eigen::VectorXd& q) const {
  for (int i = 0; i < dof(); ++i) {
    if (joints_[i].type == JointType::kContinuous) q[i] = WrapToPi(q[i]);
  }
}

Eigen::VectorXd JointSpace::lower() const {
  Eigen::VectorXd lo(dof());
  for (int i = 0; i < dof(); ++i) {
    lo[i] = joints_[i].type == JointType::kContinuous ? -kPi : joints_[i].lower;
  }
  return lo;
}

Eigen::VectorXd JointSpace::upper() const {
  Eigen::VectorXd hi(dof());
  for (int i = 0; i < dof(); ++i) {
    hi[i] = joints_[i].type == JointType::kContinuous ? kPi : joints_[i].upper;
  }
  return hi;
}

}  // namespace taskseq::kinematics
