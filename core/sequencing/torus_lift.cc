#include "core/sequencing/torus_lift.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "core/common/random.h"
#include "core/common/stop_status.h"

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
  return TorusSpace(limits, limits, {});
}

std::optional<kinematics::JointSpace> TorusSpace(const kinematics::JointSpace& limits,
                                                 const kinematics::JointSpace& window,
                                                 const std::vector<bool>& walled) {
  std::vector<kinematics::JointLimit> joints = limits.joints();
  bool any = false;
  for (size_t i = 0; i < joints.size(); ++i) {
    kinematics::JointLimit& j = joints[i];
    if (!IsWide(j)) continue;
    if (i < walled.size() && walled[i]) {
      j = window.joints()[i];
      continue;
    }
    j.type = kinematics::JointType::kContinuous;
    any = true;
  }
  if (!any) return std::nullopt;
  return *kinematics::JointSpace::Create(std::move(joints));
}

absl::StatusOr<std::vector<bool>> WalledSeams(const kinematics::JointSpace& limits,
                                              const kinematics::JointSpace& window,
                                              const collision::ConfigurationChecker& checker,
                                              uint64_t seed, const common::Termination& stop,
                                              int samples) {
  const int dof = limits.dof();
  const Eigen::VectorXd lower = window.lower();
  const Eigen::VectorXd range = window.upper() - lower;
  std::vector<bool> walled(dof, false);
  common::Rng rng(seed);
  Eigen::VectorXd q(dof);
  for (int i = 0; i < dof; ++i) {
    if (!IsWide(limits.joints()[i])) continue;
    walled[i] = true;
    for (int s = 0; s < samples && walled[i]; ++s) {
      if (stop.ShouldStop()) return common::StopStatus(stop, "walled seams");
      for (int k = 0; k < dof; ++k) q[k] = lower[k] + rng.Uniform() * range[k];
      q[i] = lower[i];
      walled[i] = !checker.IsFree(q);
    }
  }
  return walled;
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

namespace {

// The tour's legs unwrapped one after another, relative to its first configuration: each
// step as the torus took it, so a winding tour ends whole turns from where it began.
std::vector<std::vector<Eigen::VectorXd>> Unwrap(const std::vector<bool>& wide,
                                                 const SequencingResult& result) {
  const auto dof = static_cast<Eigen::Index>(wide.size());
  std::vector<std::vector<Eigen::VectorXd>> paths;
  Eigen::VectorXd at = Eigen::VectorXd::Zero(dof);
  for (const Leg& leg : result.legs) {
    std::vector<Eigen::VectorXd>& path = paths.emplace_back();
    path.push_back(at);
    for (size_t k = 1; k < leg.path.size(); ++k) {
      Eigen::VectorXd step = leg.path[k] - leg.path[k - 1];
      for (Eigen::Index i = 0; i < dof; ++i) {
        if (wide[i]) step[i] = kinematics::WrapToPi(step[i]);
      }
      at = path.back() + step;
      path.push_back(at);
    }
  }
  return paths;
}

// The copy shift (2 pi k per wide joint) of q_first that keeps `paths` (relative to it)
// inside the limits: home's own copy with a home, else the one nearest the range's middle.
std::optional<Eigen::VectorXd> TourShift(const kinematics::JointSpace& limits,
                                         const std::vector<bool>& wide,
                                         const std::optional<Eigen::VectorXd>& q_home,
                                         const Eigen::VectorXd& q_first,
                                         const std::vector<std::vector<Eigen::VectorXd>>& paths) {
  const Eigen::Index dof = q_first.size();
  Eigen::VectorXd low = Eigen::VectorXd::Zero(dof);
  Eigen::VectorXd high = Eigen::VectorXd::Zero(dof);
  for (const auto& path : paths) {
    for (const Eigen::VectorXd& q : path) {
      low = low.cwiseMin(q);
      high = high.cwiseMax(q);
    }
  }
  Eigen::VectorXd shift = Eigen::VectorXd::Zero(dof);
  for (Eigen::Index i = 0; i < dof; ++i) {
    if (!wide[i]) continue;
    const kinematics::JointLimit& j = limits.joints()[i];
    std::optional<double> k;
    if (q_home) {
      k = std::round(((*q_home)[i] - q_first[i]) / kTwoPi);
      const double start = q_first[i] + kTwoPi * *k;
      if (start + low[i] < j.lower - kTolerance || start + high[i] > j.upper + kTolerance) {
        return std::nullopt;
      }
    } else {
      k = CopyShift(q_first[i], low[i], high[i], j.lower, j.upper);
      if (!k) return std::nullopt;
    }
    shift[i] = kTwoPi * *k;
  }
  return shift;
}

// `result` with its legs' paths replaced by `paths` (relative to q_first) at `shift`, and
// leg `planned` (if any) by its absolute path `planned_path`.
void Apply(const kinematics::JointSpace& limits, const std::optional<Eigen::VectorXd>& q_home,
           const Eigen::VectorXd& q_first, const Eigen::VectorXd& shift,
           std::vector<std::vector<Eigen::VectorXd>> paths, int planned,
           std::vector<Eigen::VectorXd> planned_path, SequencingResult& result) {
  result.cost = 0.0;
  for (size_t l = 0; l < result.legs.size(); ++l) {
    Leg& leg = result.legs[l];
    if (static_cast<int>(l) == planned) {
      leg.estimated_cost = limits.Distance(paths[l].front(), paths[l].back());
      leg.path.swap(planned_path);
    } else {
      leg.path = std::move(paths[l]);
      for (Eigen::VectorXd& q : leg.path) q = limits.Normalize(q + q_first + shift);
    }
    if (q_home && l == 0) leg.path.front() = *q_home;
    if (q_home && l + 1 == result.legs.size()) leg.path.back() = *q_home;
    leg.cost = limits.PathLength(leg.path);
    result.cost += leg.cost;
    result.stops[l].q = leg.path.front();
  }
}

}  // namespace

absl::StatusOr<bool> LiftIntoLimits(const kinematics::JointSpace& limits,
                                    const kinematics::JointSpace& torus,
                                    const std::optional<Eigen::VectorXd>& q_home,
                                    const LegPlanner& plan, int max_plans, SequencingResult& result,
                                    double cost_to_beat) {
  if (result.legs.empty()) return true;
  const int dof = limits.dof();
  // Joints the torus wraps; one it keeps cut (a walled seam) stays in its window's interval.
  std::vector<bool> wide(dof);
  for (int i = 0; i < dof; ++i) {
    wide[i] =
        torus.joints()[i].type == kinematics::JointType::kContinuous && IsWide(limits.joints()[i]);
  }
  const Eigen::VectorXd q_first = result.legs.front().path.front();
  std::vector<std::vector<Eigen::VectorXd>> paths = Unwrap(wide, result);
  const Eigen::VectorXd turns = (paths.back().back() / kTwoPi).array().round().matrix();
  if (turns.isZero()) {
    const std::optional<Eigen::VectorXd> shift = TourShift(limits, wide, q_home, q_first, paths);
    if (!shift) return false;
    Apply(limits, q_home, q_first, *shift, std::move(paths), -1, {}, result);
    return true;
  }
  // The tour winds: one leg goes back the long way round, taking the turns off every leg
  // after it. Its straight motion that way bounds its cost from below.
  const Eigen::VectorXd unwind = -kTwoPi * turns;
  std::vector<std::pair<double, int>> by_bound;
  for (size_t l = 0; l < paths.size(); ++l) {
    const Eigen::VectorXd motion = paths[l].back() - paths[l].front() + unwind;
    by_bound.emplace_back(motion.norm() - result.legs[l].cost, static_cast<int>(l));
  }
  std::sort(by_bound.begin(), by_bound.end());
  struct Best {
    double extra;
    int leg;
    Eigen::VectorXd shift;
    std::vector<std::vector<Eigen::VectorXd>> paths;  // relative, that leg the long way
    std::vector<Eigen::VectorXd> path;                // the leg as planned
  };
  std::optional<Best> best;
  int plans = 0;
  for (const auto& [bound, l] : by_bound) {
    if ((best && bound >= best->extra) || plans == max_plans ||
        result.cost + bound >= cost_to_beat) {
      break;
    }
    std::vector<std::vector<Eigen::VectorXd>> trial = paths;
    trial[l] = {paths[l].front(), paths[l].back() + unwind};
    for (size_t after = l + 1; after < trial.size(); ++after) {
      for (Eigen::VectorXd& q : trial[after]) q += unwind;
    }
    const std::optional<Eigen::VectorXd> shift = TourShift(limits, wide, q_home, q_first, trial);
    if (!shift) continue;
    Eigen::VectorXd q_from = q_first + *shift + trial[l].front();
    Eigen::VectorXd q_to = q_first + *shift + trial[l].back();
    if (q_home && l == 0) q_from = *q_home;
    if (q_home && l + 1 == static_cast<int>(trial.size())) q_to = *q_home;
    ++plans;
    absl::StatusOr<std::vector<Eigen::VectorXd>> path = plan(l, q_from, q_to);
    if (absl::IsNotFound(path.status())) continue;
    if (!path.ok()) return path.status();
    const double extra = limits.PathLength(*path) - result.legs[l].cost;
    if (!best || extra < best->extra) {
      best = Best{extra, l, *shift, std::move(trial), *std::move(path)};
    }
  }
  if (!best) return false;
  Apply(limits, q_home, q_first, best->shift, std::move(best->paths), best->leg,
        std::move(best->path), result);
  return true;
}

double LiftedTourBound(const kinematics::JointSpace& torus,
                       const std::vector<Eigen::VectorXd>& stops) {
  if (stops.size() < 2) return 0.0;
  std::vector<Eigen::VectorXd> steps;
  Eigen::VectorXd net = Eigen::VectorXd::Zero(torus.dof());
  double cost = 0.0;
  for (size_t l = 0; l < stops.size(); ++l) {
    steps.push_back(torus.Difference(stops[l], stops[(l + 1) % stops.size()]));
    net += steps.back();
    cost += steps.back().norm();
  }
  const Eigen::VectorXd unwind = -kTwoPi * (net / kTwoPi).array().round().matrix();
  if (unwind.isZero()) return cost;
  double extra = std::numeric_limits<double>::infinity();
  for (const Eigen::VectorXd& step : steps) {
    extra = std::min(extra, (step + unwind).norm() - step.norm());
  }
  return cost + extra;
}

}  // namespace taskseq::sequencing
