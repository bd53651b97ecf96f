#include "core/sequencing/torus_lift.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace taskseq::sequencing {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kTolerance = 1e-9;

bool IsWide(const kinematics::JointLimit& j) {
  return j.type == kinematics::JointType::kRevolute && j.upper - j.lower > kTwoPi + kTolerance;
}

// The shift k (copy q + 2 pi k) that keeps [q + low, q + high] inside [lower, upper], nearest
// to the range's middle; nullopt when none does.
std::optional<double> CopyShift(double q, double low, double high, double lower, double upper) {
  const double k_min = std::ceil((lower - kTolerance - q - low) / kTwoPi);
  const double k_max = std::floor((upper + kTolerance - q - high) / kTwoPi);
  if (k_min > k_max) return std::nullopt;
  const double middle = 0.5 * (lower + upper) - q - 0.5 * (low + high);
  return std::clamp(std::round(middle / kTwoPi), k_min, k_max);
}

}  // namespace

std::optional<kinematics::JointSpace> TorusSpace(const kinematics::JointSpace& limits) {
  std::vector<kinematics::JointLimit> joints = limits.joints();
  bool any = false;
  for (kinematics::JointLimit& j : joints) {
    if (!IsWide(j)) continue;
    j.type = kinematics::JointType::kContinuous;
    any = true;
  }
  if (!any) return std::nullopt;
  return *kinematics::JointSpace::Create(std::move(joints));
}

kinematics::JointSpace WindowSpace(const kinematics::JointSpace& limits,
                                   const std::optional<Eigen::VectorXd>& q_centre) {
  std::vector<kinematics::JointLimit> joints = limits.joints();
  for (size_t i = 0; i < joints.size(); ++i) {
    kinematics::JointLimit& j = joints[i];
    if (!IsWide(j)) continue;
    // The range's middle when its window holds q_centre: a job cut to that window (a UR arm's
    // +-pi) is then among this window's, so the wider range never does worse than it.
    const double middle = 0.5 * (j.lower + j.upper);
    const double centre =
        q_centre && std::abs((*q_centre)[static_cast<long>(i)] - middle) > std::numbers::pi
            ? (*q_centre)[static_cast<long>(i)]
            : middle;
    const double lower = std::clamp(centre - std::numbers::pi, j.lower, j.upper - kTwoPi);
    j.lower = lower;
    j.upper = lower + kTwoPi;
  }
  return *kinematics::JointSpace::Create(std::move(joints));
}

bool LiftIntoLimits(const kinematics::JointSpace& limits,
                    const std::optional<Eigen::VectorXd>& q_home, SequencingResult& result) {
  if (result.legs.empty()) return true;
  const int dof = limits.dof();
  std::vector<bool> wide(dof);
  for (int i = 0; i < dof; ++i) wide[i] = IsWide(limits.joints()[i]);
  // Unwrap the legs in order, each from where the last one ended.
  const Eigen::VectorXd q_first = result.legs.front().path.front();
  std::vector<std::vector<Eigen::VectorXd>> paths;
  Eigen::VectorXd at = q_first;
  Eigen::VectorXd low = Eigen::VectorXd::Zero(dof);
  Eigen::VectorXd high = Eigen::VectorXd::Zero(dof);
  for (const Leg& leg : result.legs) {
    std::vector<Eigen::VectorXd>& path = paths.emplace_back();
    path.push_back(at);
    for (size_t k = 1; k < leg.path.size(); ++k) {
      Eigen::VectorXd step = leg.path[k] - leg.path[k - 1];
      for (int i = 0; i < dof; ++i) {
        if (wide[i]) step[i] = kinematics::WrapToPi(step[i]);
      }
      at = path.back() + step;
      path.push_back(at);
      low = low.cwiseMin(at - q_first);
      high = high.cwiseMax(at - q_first);
    }
  }
  // A tour that winds round a joint does not close in the limits.
  if ((at - q_first).cwiseAbs().maxCoeff() > 1e-6) return false;
  Eigen::VectorXd shift = Eigen::VectorXd::Zero(dof);
  for (int i = 0; i < dof; ++i) {
    if (!wide[i]) continue;
    const kinematics::JointLimit& j = limits.joints()[i];
    std::optional<double> k;
    if (q_home) {
      k = std::round(((*q_home)[i] - q_first[i]) / kTwoPi);
      const double start = q_first[i] + kTwoPi * *k;
      if (start + low[i] < j.lower - kTolerance || start + high[i] > j.upper + kTolerance) {
        return false;
      }
    } else {
      k = CopyShift(q_first[i], low[i], high[i], j.lower, j.upper);
      if (!k) return false;
    }
    shift[i] = kTwoPi * *k;
  }
  result.cost = 0.0;
  for (size_t l = 0; l < result.legs.size(); ++l) {
    Leg& leg = result.legs[l];
    leg.path = std::move(paths[l]);
    for (Eigen::VectorXd& q : leg.path) q = limits.Normalize(q + shift);
    if (q_home && l == 0) leg.path.front() = *q_home;
    if (q_home && l + 1 == result.legs.size()) leg.path.back() = *q_home;
    leg.cost = limits.PathLength(leg.path);
    result.cost += leg.cost;
    result.stops[l].q = leg.path.front();
  }
  return true;
}

}  // namespace taskseq::sequencing
