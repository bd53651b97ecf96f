#include "core/sequencing/pipeline.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/common/random.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"
#include "core/refine/fresh_plan.h"
#include "core/sequencing/robotsp.h"
#include "core/sequencing/solve_state.h"
#include "core/sequencing/stages.h"
#include "core/sequencing/torus_lift.h"

namespace taskseq::sequencing {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

bool UsesLazyCosts(const SequencingOptions& options, const kinematics::JointSpace& space) {
  return options.edge_cost_mode == EdgeCostMode::kLazy ||
         (options.edge_cost_mode == EdgeCostMode::kAuto && space.dof() > 3);
}

// Steps 1-3: correlate, estimate, solve the GTSP from the task-space tour (so ours starts
// where the classical method ends). A correlated graph that admits no tour is widened.
absl::Status ChooseTour(SolveState& state) {
  CorrelationOptions correlation = state.options.correlation;
  const int tasks = static_cast<int>(state.configs.reachable.size());
  // Correlation comes first, so a job whose pairs do not fit in memory is refused before
  // any tour is searched; the seed is the task-space tour, searched once. Windows keep the
  // seed's order on the large scale, so there its legs are made edges: a leg that is none
  // could stay. (The whole search does better without: from a seed it can keep, it stays
  // near it; 75.96 against 62.15 rad on examples/ur5_shelf.json.)
  TASKSEQ_RETURN_IF_ERROR(CorrelatePairs(state, correlation));
  const auto widen = [&] {
    correlation.k = std::max(1, correlation.k * 2);
    return CorrelatePairs(state, correlation);
  };
  // Tasks correlated in pieces admit no tour (home, paired with every configuration, joins
  // two): the relation is widened at once, not after a search that can only fail. In
  // windows the seed's legs join the pieces.
  const bool windows = SolvesInWindows(state);
  const int pieces = state.configs.home >= 0 ? 2 : 1;
  while (!windows && state.correlated_components > pieces && correlation.k < tasks - 1) {
    TASKSEQ_RETURN_IF_ERROR(widen());
  }
  state.clock.Next("gtsp");
  TASKSEQ_ASSIGN_OR_RETURN(const std::vector<int> seed_order,
                           TaskSpaceClusterOrder(state, /*use_warm_start=*/true));
  if (windows) {
    TASKSEQ_RETURN_IF_ERROR(CorrelateConsecutive(state, seed_order));
  }
  TASKSEQ_RETURN_IF_ERROR(CheckRaisedLegs(state));
  state.clock.Next("gtsp");
  TASKSEQ_ASSIGN_OR_RETURN(const std::vector<int> seed_tour,
                           BestConfigurationsForOrder(state, seed_order, {}));
  while (true) {
    absl::StatusOr<gtsp::GtspTour> tour = SolveGtsp(state, seed_tour, /*resolve=*/false);
    if (tour.ok()) {
      state.tour = tour->vertices;
      state.result.stats.estimated_tour_cost = tour->cost;
      return common::StopStatus(state.stop, "gtsp");
    }
    if (tour.status().code() != absl::StatusCode::kNotFound || correlation.k >= tasks - 1) {
      return tour.status();
    }
    TASKSEQ_RETURN_IF_ERROR(widen());
    state.clock.Next("gtsp");
  }
}

// Our method up to refinement: configurations, roadmap, steps 1-3, lazy confirmation.
absl::Status ChooseTaskseqTour(SolveState& state) {
  TASKSEQ_RETURN_IF_ERROR(ComputeConfigurations(state, /*torus_copies=*/true));
  if (state.configs.reachable.empty()) return absl::OkStatus();
  TASKSEQ_RETURN_IF_ERROR(BuildRoadmap(state));
  TASKSEQ_RETURN_IF_ERROR(MakeEdgeCosts(state, UsesLazyCosts(state.options, state.space)));
  TASKSEQ_RETURN_IF_ERROR(ChooseTour(state));
  return ConfirmCheckedTour(state);
}

// The method's tour of checked legs (empty when no task is reachable).
absl::Status ChooseCheckedTour(SolveState& state) {
  return state.options.method == Method::kRoboTsp ? ChooseRoboTspTour(state)
                                                  : ChooseTaskseqTour(state);
}

// Step 4, and for ours the confirmation with refined costs.
absl::Status RefineCheckedTour(SolveState& state) {
  if (state.tour.empty()) return absl::OkStatus();
  TASKSEQ_RETURN_IF_ERROR(RefineTour(state, state.tour));
  return state.options.method == Method::kRoboTsp ? absl::OkStatus() : ConfirmRefinedTour(state);
}

// The result of `state`'s solve once its stages ended with `status`.
absl::StatusOr<SequencingResult> ResultOf(SolveState& state, const absl::Status& status) {
  if (status.ok()) return TakeResult(state);
  // A spent time budget after a refined tour exists returns that tour, marked.
  if (absl::IsDeadlineExceeded(status) && state.tour_refined) {
    state.result.stop_reason = common::StopReason::kBudget;
    return TakeResult(state);
  }
  return status;
}

// The stages of one method in the problem's joint space.
absl::StatusOr<SequencingResult> SolveStages(const Problem& problem,
                                             const SequencingOptions& options,
                                             const common::Termination& stop,
                                             const common::ProgressSink& progress) {
  SolveState state(problem, options, stop, progress);
  absl::Status status = ChooseCheckedTour(state);
  if (status.ok()) status = RefineCheckedTour(state);
  return ResultOf(state, status);
}

// At most this many legs are planned the long way round a joint for a winding torus tour,
// each by at most this many RRTConnect iterations (the outer safety stop: a second).
constexpr int kLongWayPlans = 2;
constexpr long kLongWayPlanIterations = 1000;

// Lifts the torus tour `lifted`, solved in `torus`, into `limits`. A leg sent the long way round is
// its straight motion when that is free at the validation resolution; else a fresh plan at the
// estimation resolution, refined as roadmap paths are (but for STOMP). NotFound when the tour does
// not lift below `cost_to_beat`.
absl::Status LiftTorusTour(const Problem& problem, const kinematics::JointSpace& torus,
                           const SequencingOptions& options, const common::Termination& stop,
                           const common::ProgressSink& progress, double cost_to_beat,
                           SequencingResult& lifted) {
  const kinematics::JointSpace& limits = problem.cell->joint_space();
  const collision::ConfigurationChecker& checker = problem.cell->checker();
  const collision::MotionChecker coarse(limits, checker, options.resolution);
  const collision::MotionChecker fine(limits, checker, options.validation_resolution);
  // STOMP on a leg round a joint costs seconds at the validation resolution.
  refine::LegRefineOptions refine_options = RefineOptionsOf(options);
  refine_options.smooth = false;
  const refine::LegRefiner refiner(fine, refine_options);
  bool time_limit_hit = false;
  const LegPlanner long_way =
      [&](int leg, const Eigen::VectorXd& q_from,
          const Eigen::VectorXd& q_to) -> absl::StatusOr<std::vector<Eigen::VectorXd>> {
    common::Report(progress, {"lift", 0, 1, lifted.cost,
                              absl::StrCat("the torus tour winds round a joint: leg ", leg,
                                           " planned the long way round")});
    if (fine.IsFree(q_from, q_to)) return std::vector<Eigen::VectorXd>{q_from, q_to};
    refine::FreshPlanOptions o;
    o.max_iterations = kLongWayPlanIterations;
    o.seed = common::DeriveSeed(options.seed, static_cast<uint64_t>(leg));
    const refine::FreshPlan plan = refine::PlanFresh(q_from, q_to, coarse, o, stop);
    TASKSEQ_RETURN_IF_ERROR(common::StopStatus(stop, "lift"));
    time_limit_hit |= plan.time_limit_hit;
    if (!plan.found()) return absl::NotFoundError("no plan the long way round");
    absl::StatusOr<refine::RefinedLeg> refined = refiner.Refine(plan.path, o.seed, stop);
    if (!refined.ok()) return refined.status();
    return std::move(refined->path);
  };
  const auto start = std::chrono::steady_clock::now();
  const long checks_before = checker.num_checks();
  absl::StatusOr<bool> lifts =
      LiftIntoLimits(limits, torus, problem.q_home, long_way, kLongWayPlans, lifted, cost_to_beat);
  AddStageTime(lifted.timings, "lift",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  lifted.stats.collision_checks += checker.num_checks() - checks_before;
  if (!lifts.ok()) return lifts.status();
  if (time_limit_hit || refiner.time_limits_hit() > 0) {
    lifted.stop_reason = common::StopReason::kBudget;
  }
  if (!*lifts) {
    common::Report(progress, {"lift", 1, 1, lifted.cost, "the torus tour does not lift"});
    return absl::NotFoundError("no collision-free tour: the torus tour does not lift");
  }
  return absl::OkStatus();
}

// The joint distance of `state`'s tour, leg by leg: no refinement of it can be shorter.
double TourBound(const SolveState& state) {
  double bound = 0.0;
  for (const roadmap::PairKey& key : LegKeys(state.tour)) {
    bound += state.space.Distance(state.configs.qs[key.first], state.configs.qs[key.second]);
  }
  return bound;
}

// The configurations of `state`'s tour, in its order.
std::vector<Eigen::VectorXd> TourConfigurations(const SolveState& state) {
  std::vector<Eigen::VectorXd> qs;
  for (const int v : state.tour) qs.push_back(state.configs.qs[v]);
  return qs;
}

// Cold trials of the torus's first GTSP solve (fast mode has 2). Its warm start, the window's
// tour, sits in one of the arm's IK branches; on the torus another branch, with its wrists'
// copies, can be cheaper, and local search from the warm start seldom reaches it: on
// robot_bench's shelf at +-2pi, 5 of 8 seeds did with 4 trials, 1 of 8 with 2.
constexpr int kTorusColdTrials = 4;

// Torus C-space: first the tour in a 2pi window of the limits (every configuration has a
// copy there), then the solve on the torus seeded with its order and sampled on its roadmap's
// nodes (the window is a fundamental domain of the torus), the torus tour lifted into the
// limits. The cheaper of the two is the answer: a wider range never costs more. Each tour's
// bound decides which is refined first, so that the other is refined only when it can win:
// a torus tour that winds round a joint costs a leg the long way round, usually more than
// the window's tour.
absl::StatusOr<SequencingResult> SolveOnTheTorus(const Problem& problem,
                                                 const SequencingOptions& options,
                                                 const common::Termination& stop,
                                                 const common::ProgressSink& progress) {
  const kinematics::JointSpace& limits = problem.cell->joint_space();
  const long checks_at_start = problem.cell->checker().num_checks();
  const CellInSpace window_cell(*problem.cell, WindowSpace(limits, problem.q_home));
  Problem in_window = problem;
  in_window.cell = &window_cell;
  in_window.roadmap = nullptr;  // A shared roadmap spans the limits: its paths leave the window.
  const common::ProgressSink window_progress = common::InPass(progress, 1, 2);
  const common::ProgressSink torus_progress = common::InPass(progress, 2, 2);
  SolveState window(in_window, options, stop, window_progress);
  const absl::Status chosen = ChooseCheckedTour(window);
  if (!chosen.ok() && !absl::IsNotFound(chosen)) return chosen;
  if (chosen.ok() && window.configs.reachable.empty()) return ResultOf(window, chosen);
  window.clock.Next("");  // Its clock rests while the torus is solved.

  // A joint whose window seam is a wall stays cut there: its torus legs across the seam would
  // all be blocked, each found so only by a lazy check and a detour search.
  TASKSEQ_ASSIGN_OR_RETURN(const std::vector<bool> walled,
                           WalledSeams(limits, window.space, problem.cell->checker(),
                                       common::DeriveSeed(options.seed, 2), stop));
  const std::optional<kinematics::JointSpace> torus = TorusSpace(limits, window.space, walled);
  if (!torus) {  // Every wide joint walled: the torus is the window.
    if (!chosen.ok()) return chosen;
    return ResultOf(window, RefineCheckedTour(window));
  }
  const bool cut = std::find(walled.begin(), walled.end(), true) != walled.end();
  const CellInSpace torus_cell(*problem.cell, *torus);
  Problem on_torus = problem;
  on_torus.cell = &torus_cell;
  // A shared roadmap spans the limits, beyond a cut joint's interval.
  if (cut) on_torus.roadmap = nullptr;
  if (problem.q_home) on_torus.q_home = torus->Normalize(*problem.q_home);
  if (on_torus.warm_start_order.empty()) {
    for (const int v : window.tour) {
      const int t = window.configs.task_of[v];
      on_torus.warm_start_order.push_back(t < 0 ? "home" : problem.tasks[t].id);
    }
  }
  // The window's solve stays in memory while the torus is solved: both share the limit.
  SequencingOptions torus_options = options;
  if (options.memory_limit_bytes > 0.0) {
    torus_options.memory_limit_bytes =
        std::max(1.0, options.memory_limit_bytes - window.memory.used_bytes());
  }
  std::optional<roadmap::Roadmap> torus_roadmap;
  if (on_torus.roadmap == nullptr && window.roadmap != nullptr) {
    absl::StatusOr<roadmap::Roadmap> connected = roadmap::Roadmap::FromFreeNodes(
        *torus, window.roadmap->nodes(), options.roadmap, stop, torus_progress, &window.memory);
    if (!connected.ok()) return connected.status();
    torus_roadmap = *std::move(connected);
    on_torus.roadmap = &*torus_roadmap;
  }
  SolveState on(on_torus, torus_options, stop, torus_progress);
  on.first_solve_cold_trials = kTorusColdTrials;
  // Where the window's legs are the torus's motions, those it found blocked are blocked there
  // too: checked before the torus's first GTSP solve, not one lazy round each.
  on.raised_elsewhere = RaisedLegsSharedWith(window, *torus);
  const absl::Status torus_chosen = ChooseCheckedTour(on);
  if (!torus_chosen.ok() && !absl::IsNotFound(torus_chosen)) return torus_chosen;
  on.clock.Next("");
  if (!chosen.ok() && !torus_chosen.ok()) return torus_chosen;

  const double window_bound = chosen.ok() ? TourBound(window) : kInfinity;
  const double torus_bound =
      torus_chosen.ok() ? LiftedTourBound(*torus, TourConfigurations(on)) : kInfinity;
  std::optional<absl::StatusOr<SequencingResult>> refined;  // the window's tour, refined
  const auto refine_window = [&]() -> absl::Status {
    refined = ResultOf(window, RefineCheckedTour(window));
    return refined->ok() || absl::IsNotFound(refined->status()) ? absl::OkStatus()
                                                                : refined->status();
  };
  if (chosen.ok() && torus_bound > window_bound) TASKSEQ_RETURN_IF_ERROR(refine_window());
  const double to_beat = refined && refined->ok() ? (*refined)->cost : kInfinity;

  absl::StatusOr<SequencingResult> lifted =
      absl::NotFoundError("no collision-free tour: the torus tour is not below the window's");
  std::vector<StageTiming> torus_timings = on.result.timings;
  if (torus_chosen.ok() && torus_bound < to_beat) {
    lifted = ResultOf(on, RefineCheckedTour(on));
    if (lifted.ok()) {
      lifted->stats.estimated_peak_memory_bytes += window.memory.used_bytes();
      const absl::Status lift =
          LiftTorusTour(problem, *torus, options, stop, torus_progress, to_beat, *lifted);
      torus_timings = lifted->timings;
      if (!lift.ok()) lifted = lift;
    } else {
      torus_timings = on.result.timings;
    }
    if (!lifted.ok() && !absl::IsNotFound(lifted.status())) return lifted.status();
  }
  const bool lifted_is_answer = lifted.ok() && lifted->cost <= window_bound;
  if (chosen.ok() && !refined && !lifted_is_answer) TASKSEQ_RETURN_IF_ERROR(refine_window());

  // The cheaper tour is the answer (the window's on a tie), with the other's work added.
  const bool window_wins =
      refined && refined->ok() && (!lifted.ok() || (*refined)->cost <= lifted->cost);
  if (!window_wins && !lifted.ok()) {
    return refined && !refined->ok() ? refined->status() : lifted.status();
  }
  SequencingResult& answer = window_wins ? **refined : *lifted;
  const SequencingResult& window_result = refined && refined->ok() ? **refined : window.result;
  for (const StageTiming& t : window_wins ? torus_timings : window_result.timings) {
    AddStageTime(answer.timings, t.stage, t.seconds);
  }
  answer.stats.collision_checks = problem.cell->checker().num_checks() - checks_at_start;
  // The window's tour seeded the torus's: a budget spent on it marks the answer.
  if (window_result.stop_reason == common::StopReason::kBudget) {
    answer.stop_reason = common::StopReason::kBudget;
  }
  return std::move(answer);
}

}  // namespace

absl::Status ValidateProblem(const Problem& problem) {
  if (problem.cell == nullptr) return absl::InvalidArgumentError("problem: no robot cell");
  std::set<std::string> ids;
  for (size_t i = 0; i < problem.tasks.size(); ++i) {
    const Task& t = problem.tasks[i];
    if (t.id.empty()) return absl::InvalidArgumentError(absl::StrCat("tasks[", i, "].id: empty"));
    if (t.id == "home") {
      return absl::InvalidArgumentError(absl::StrCat("tasks[", i, "].id: 'home' is reserved"));
    }
    if (!ids.insert(t.id).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("tasks[", i, "].id: duplicate id '", t.id, "'"));
    }
  }
  if (problem.q_home) {
    const kinematics::JointSpace& space = problem.cell->joint_space();
    const std::string why = space.WhyOutside(*problem.q_home);
    if (!why.empty()) return absl::InvalidArgumentError(absl::StrCat("home: ", why));
    if (!problem.cell->checker().IsFree(*problem.q_home)) {
      return absl::InvalidArgumentError("home: the home configuration is in collision");
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<SequencingResult> Solve(const Problem& problem, const SequencingOptions& options,
                                       const common::Termination& stop,
                                       const common::ProgressSink& progress) {
  TASKSEQ_RETURN_IF_ERROR(ValidateProblem(problem));
  const kinematics::JointSpace& limits = problem.cell->joint_space();
  absl::StatusOr<SequencingResult> result = UsesLazyCosts(options, limits) && TorusSpace(limits)
                                                ? SolveOnTheTorus(problem, options, stop, progress)
                                                : SolveStages(problem, options, stop, progress);
  // Once per solve, whichever pass's tour it is.
  if (result.ok()) {
    common::Report(progress,
                   {"done", 1, 1, result->cost, absl::StrCat(result->stops.size(), " stops")});
  }
  return result;
}

}  // namespace taskseq::sequencing
