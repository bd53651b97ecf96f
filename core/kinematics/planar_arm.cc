#include "core/kinematics/planar_arm.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"
#include "core/kinematics/joint_space.h"

namespace taskseq::kinematics {

namespace {

// Below this the elbow is straight or folded: the two solutions coincide.
constexpr double kBoundaryTolerance = 1e-12;

// Two-link IK for the wrist point w, links a and b; appends (theta1, theta2) pairs.
IkSolutions SolveTwoLink(double a, double b, const Eigen::Vector2d& w) {
  IkSolutions out;
  const double r2 = w.squaredNorm();
  const double r = std::sqrt(r2);
  if (r > a + b + kBoundaryTolerance) {
    out.reason = absl::StrCat("target ", r, " m from the base is beyond the reach ", a + b, " m");
    return out;
  }
  if (r < std::abs(a - b) - kBoundaryTolerance) {
    out.reason = absl::StrCat("target ", r, " m from the base is inside the unreachable disk of ",
                              "radius ", std::abs(a - b), " m");
    return out;
  }
  if (r < kBoundaryTolerance) {
    // Only when a == b: every theta1 reaches the base, so solutions are not isolated.
    out.reason = "target is at the base: the solutions form a continuum, not isolated points";
    return out;
  }
  const double c2 = std::clamp((r2 - a * a - b * b) / (2.0 * a * b), -1.0, 1.0);
  const bool on_boundary = std::abs(std::abs(c2) - 1.0) < kBoundaryTolerance ||
                           std::abs(r - (a + b)) < kBoundaryTolerance ||
                           std::abs(r - std::abs(a - b)) < kBoundaryTolerance;
  const auto append = [&](double theta2) {
    const double theta1 =
        std::atan2(w.y(), w.x()) - std::atan2(b * std::sin(theta2), a + b * std::cos(theta2));
    Eigen::VectorXd q(2);
    q << WrapToPi(theta1), WrapToPi(theta2);
    out.solutions.push_back(q);
  };
  if (on_boundary) {
    append(c2 >= 0.0 ? 0.0 : std::numbers::pi);
  } else {
    const double s2 = std::sqrt(1.0 - c2 * c2);
    append(std::atan2(s2, c2));
    append(std::atan2(-s2, c2));
  }
  return out;
}

}  // namespace

absl::StatusOr<PlanarArm> PlanarArm::Create(std::vector<double> link_lengths) {
  if (link_lengths.empty()) return absl::InvalidArgumentError("link_lengths: no links");
  for (size_t i = 0; i < link_lengths.size(); ++i) {
    if (!std::isfinite(link_lengths[i]) || link_lengths[i] <= 0.0) {
      return absl::InvalidArgumentError(
          absl::StrCat("link_lengths[", i, "]: must be finite and > 0, got ", link_lengths[i]));
    }
  }
  return PlanarArm(std::move(link_lengths));
}

double PlanarArm::reach() const {
  double sum = 0.0;
  for (double l : link_lengths_) sum += l;
  return sum;
}

PlanarToolPose PlanarArm::CalcToolPose(const Eigen::VectorXd& q) const {
  TASKSEQ_DEMAND(q.size() == dof());
  PlanarToolPose pose{Eigen::Vector2d::Zero(), 0.0};
  double heading = 0.0;
  for (int i = 0; i < dof(); ++i) {
    heading += q[i];
    pose.p_BT += link_lengths_[i] * Eigen::Vector2d(std::cos(heading), std::sin(heading));
  }
  pose.phi_BT = WrapToPi(heading);
  return pose;
}

std::vector<Eigen::Vector2d> PlanarArm::CalcJointPositions(const Eigen::VectorXd& q) const {
  TASKSEQ_DEMAND(q.size() == dof());
  std::vector<Eigen::Vector2d> points{Eigen::Vector2d::Zero()};
  double heading = 0.0;
  for (int i = 0; i < dof(); ++i) {
    heading += q[i];
    const Eigen::Vector2d next =
        points.back() + link_lengths_[i] * Eigen::Vector2d(std::cos(heading), std::sin(heading));
    points.push_back(next);
  }
  return points;
}

IkSolutions PlanarArm::SolvePosition(const Eigen::Vector2d& p_BT) const {
  if (dof() != 2) {
    return {{}, absl::StrCat("position IK needs a 2-link arm, this one has ", dof())};
  }
  if (!p_BT.allFinite()) return {{}, "target position is not finite"};
  return SolveTwoLink(link_lengths_[0], link_lengths_[1], p_BT);
}

IkSolutions PlanarArm::SolvePose(const Eigen::Vector2d& p_BT, double phi_BT) const {
  if (dof() != 3) {
    return {{}, absl::StrCat("pose IK needs a 3-link arm, this one has ", dof())};
  }
  if (!p_BT.allFinite() || !std::isfinite(phi_BT)) return {{}, "target pose is not finite"};
  const Eigen::Vector2d wrist =
      p_BT - link_lengths_[2] * Eigen::Vector2d(std::cos(phi_BT), std::sin(phi_BT));
  IkSolutions two = SolveTwoLink(link_lengths_[0], link_lengths_[1], wrist);
  IkSolutions out;
  if (!two.reachable()) {
    out.reason = absl::StrCat("wrist point: ", two.reason);
    return out;
  }
  for (const Eigen::VectorXd& q2 : two.solutions) {
    Eigen::VectorXd q(3);
    q << q2[0], q2[1], WrapToPi(phi_BT - q2[0] - q2[1]);
    out.solutions.push_back(q);
  }
  return out;
}

}  // namespace taskseq::kinematics
