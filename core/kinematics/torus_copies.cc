#include "core/kinematics/torus_copies.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/common/check.h"

namespace taskseq::kinematics {

namespace {

// values[i]: the admissible values of joint i for q; the copies are their cartesian
// product. Empty if some joint has none.
std::vector<std::vector<double>> JointValues(const JointSpace& space, const Eigen::VectorXd& q,
                                             double tolerance) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  TASKSEQ_DEMAND(q.size() == space.dof());
  std::vector<std::vector<double>> values(space.dof());
  for (int i = 0; i < space.dof(); ++i) {
    const JointLimit& joint = space.joints()[i];
    if (!std::isfinite(q[i])) return {};
    switch (joint.type) {
      case JointType::kContinuous:
        values[i].push_back(WrapToPi(q[i]));
        break;
      case JointType::kPrismatic:
        if (q[i] >= joint.lower - tolerance && q[i] <= joint.upper + tolerance) {
          values[i].push_back(std::clamp(q[i], joint.lower, joint.upper));
        }
        break;
      case JointType::kRevolute: {
        // JointSpace bounds the range, so the count is small and k exact.
        const double wrapped = WrapToPi(q[i]);
        const long k_min = std::lround(std::ceil((joint.lower - tolerance - wrapped) / kTwoPi));
        const long k_max = std::lround(std::floor((joint.upper + tolerance - wrapped) / kTwoPi));
        for (long k = k_min; k <= k_max; ++k) {
          values[i].push_back(
              std::clamp(wrapped + static_cast<double>(k) * kTwoPi, joint.lower, joint.upper));
        }
        break;
      }
    }
    if (values[i].empty()) return {};
  }
  return values;
}

}  // namespace

double TorusCopyCount(const JointSpace& space, const Eigen::VectorXd& q, double tolerance) {
  const std::vector<std::vector<double>> values = JointValues(space, q, tolerance);
  if (values.empty()) return 0.0;
  double count = 1.0;
  for (const auto& v : values) count *= static_cast<double>(v.size());
  return count;
}

std::vector<Eigen::VectorXd> TorusCopies(const JointSpace& space, const Eigen::VectorXd& q,
                                         double tolerance) {
  const std::vector<std::vector<double>> values = JointValues(space, q, tolerance);
  if (values.empty()) return {};
  std::vector<Eigen::VectorXd> copies;
  std::vector<size_t> index(space.dof(), 0);
  while (true) {
    Eigen::VectorXd copy(space.dof());
    for (int i = 0; i < space.dof(); ++i) copy[i] = values[i][index[i]];
    copies.push_back(std::move(copy));
    // Odometer increment, last joint fastest.
    int i = space.dof() - 1;
    while (i >= 0 && ++index[i] == values[i].size()) index[i--] = 0;
    if (i < 0) break;
  }
  return copies;
}

}  // namespace taskseq::kinematics
