#include "core/refine/leg_refiner.h"

#include "absl/strings/str_cat.h"
#include "core/common/random.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"
#include "core/refine/fresh_plan.h"
#include "core/refine/path_validation.h"

namespace taskseq::refine {

namespace {

// A repair replaces a segment (or the whole leg) that fails the fine resolution: rare, and
// worth a longer search than an improvement.
constexpr long kSegmentRepairIterations = 5000;
constexpr long kLegRepairIterations = 20000;
constexpr double kRepairTimeFactor = 25.0;
// Draws of random shortcuts at the coarser resolution after a repair, before shortening at
// the fine one.
constexpr int kShortcutRedraws = 3;

}  // namespace

std::string LegRefiner::cache_tag() const {
  return absl::StrCat("r", fine_.resolution(), "/", options_.smooth, "/",
                      options_.fresh_plan_iterations, "+", options_.fresh_plan_min_excess, "@",
                      search_.resolution(), "/", options_.stomp.iterations, "/",
                      options_.stomp.smoothness_weight, "/", options_.shortcut.seed);
}

std::vector<Eigen::VectorXd> LegRefiner::Plan(const Eigen::VectorXd& q_a,
                                              const Eigen::VectorXd& q_b,
                                              const collision::MotionChecker& motion,
                                              long iterations, double time_limit_s, uint64_t seed,
                                              const common::Termination& stop) const {
  FreshPlanOptions o;
  o.max_iterations = iterations;
  o.time_limit_s = time_limit_s;
  o.seed = seed;
  FreshPlan plan = PlanFresh(q_a, q_b, motion, o, stop);
  if (plan.time_limit_hit) time_limits_hit_.fetch_add(1, std::memory_order_relaxed);
  return std::move(plan.path);
}

// The roadmap path passed the estimation resolution; a segment that fails the fine one
// grazes an obstacle: replace just that segment by a fresh local plan, else the whole leg.
std::vector<Eigen::VectorXd> LegRefiner::Repair(const std::vector<Eigen::VectorXd>& rough,
                                                uint64_t seed,
                                                const common::Termination& stop) const {
  const double repair_time = kRepairTimeFactor * options_.fresh_plan_time_limit_s;
  std::vector<Eigen::VectorXd> path{rough.front()};
  for (size_t i = 1; i < rough.size(); ++i) {
    if (fine_.IsFree(rough[i - 1], rough[i])) {
      path.push_back(rough[i]);
      continue;
    }
    const std::vector<Eigen::VectorXd> detour =
        Plan(rough[i - 1], rough[i], fine_, kSegmentRepairIterations, repair_time, seed + i, stop);
    if (!detour.empty()) {
      path.insert(path.end(), detour.begin() + 1, detour.end());
      continue;
    }
    return Plan(rough.front(), rough.back(), fine_, kLegRepairIterations, 4.0 * repair_time, seed,
                stop);
  }
  return path;
}

// Shortcuts are tried at the coarser resolution (a fifth of the checks, on the long segments
// random shortcuts cut) and the result must pass the fine one. The roadmap path is shortened
// before it is repaired: nearly every one passes the fine resolution, and then only what the
// shortcuts leave of it is checked finely. Where the shortened path grazes, the roadmap path
// is repaired and shortened again with other random shortcuts: they graze elsewhere, if at
// all, and pass the fine resolution for a fraction of the checks of shortening at it (an
// accepted shortcut costs its whole length there), which is done only when they fail too.
std::vector<Eigen::VectorXd> LegRefiner::ShortenAndRepair(const std::vector<Eigen::VectorXd>& rough,
                                                          uint64_t seed,
                                                          const common::Termination& stop) const {
  ShortcutOptions shortcut = options_.shortcut;
  shortcut.seed = seed;
  std::vector<Eigen::VectorXd> shorter = ShortenPath(rough, search_, shortcut, stop);
  if (WhyPathInvalid(shorter, fine_).empty()) return shorter;
  const std::vector<Eigen::VectorXd> repaired = Repair(rough, seed, stop);
  if (repaired.empty()) return {};
  for (int draw = 1; draw <= kShortcutRedraws; ++draw) {
    ShortcutOptions redrawn = shortcut;
    redrawn.seed = common::DeriveSeed(seed, static_cast<uint64_t>(draw));
    shorter = ShortenPath(repaired, search_, redrawn, stop);
    if (WhyPathInvalid(shorter, fine_).empty()) return shorter;
  }
  shorter = ShortenPath(repaired, fine_, shortcut, stop);
  if (!WhyPathInvalid(shorter, fine_).empty()) return {};
  return shorter;
}

// Searching and shortening at the coarser resolution costs a fraction of the checks (most of
// the fresh plan's, which rarely wins); a shorter candidate must then pass the fine one.
std::vector<Eigen::VectorXd> LegRefiner::FreshCandidate(const std::vector<Eigen::VectorXd>& path,
                                                        uint64_t seed,
                                                        const common::Termination& stop) const {
  const std::vector<Eigen::VectorXd> fresh =
      Plan(path.front(), path.back(), search_, options_.fresh_plan_iterations,
           options_.fresh_plan_time_limit_s, seed ^ 0x5bd1e995u, stop);
  if (fresh.empty()) return {};
  ShortcutOptions shortcut = options_.shortcut;
  shortcut.seed = seed;
  std::vector<Eigen::VectorXd> shorter = ShortenPath(fresh, search_, shortcut, stop);
  if (fine_.space().PathLength(shorter) >= fine_.space().PathLength(path) - 1e-9) return {};
  if (!WhyPathInvalid(shorter, fine_).empty()) return {};
  return shorter;
}

absl::StatusOr<RefinedLeg> LegRefiner::Refine(const std::vector<Eigen::VectorXd>& rough,
                                              uint64_t seed,
                                              const common::Termination& stop) const {
  if (rough.empty()) return absl::InternalError("refinement: a leg has no path to refine");
  std::vector<Eigen::VectorXd> path = ShortenAndRepair(rough, seed, stop);
  TASKSEQ_RETURN_IF_ERROR(common::StopStatus(stop, "refine"));
  if (path.empty()) {
    return absl::NotFoundError(
        "no collision-free tour: a leg's roadmap path fails fine validation and no fresh plan "
        "was found");
  }
  if (options_.smooth && path.size() > 2) {
    StompOptions stomp = options_.stomp;
    stomp.seed = seed;
    StompResult smoothed = SmoothPath(path, search_, fine_, stomp, stop);
    if (smoothed.improved) path = std::move(smoothed.path);
  }
  // A fresh plan, shortened, replaces the leg when it is shorter (a roadmap path can sit
  // in the wrong homotopy class of a narrow passage).
  const auto& space = fine_.space();
  const double straight = space.Distance(path.front(), path.back());
  if (options_.fresh_plan_iterations > 0 && path.size() > 2 &&
      space.PathLength(path) > (1.0 + options_.fresh_plan_min_excess) * straight) {
    std::vector<Eigen::VectorXd> fresh = FreshCandidate(path, seed, stop);
    if (!fresh.empty()) path = std::move(fresh);
  }
  TASKSEQ_RETURN_IF_ERROR(common::StopStatus(stop, "refine"));
  // Every path the leg may be has passed the fine resolution, inside the limits, where it
  // was made: shortened or repaired, smoothed, or planned fresh. Checking it again cost a
  // detour's refinement a tenth of its time.
  return RefinedLeg{path, fine_.space().PathLength(path)};
}

}  // namespace taskseq::refine
