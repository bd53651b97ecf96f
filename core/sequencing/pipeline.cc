#include "core/sequencing/pipeline.h"

#include <algorithm>
#include <chrono>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/common/random.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"
#include "core/sequencing/robotsp.h"
#include "core/sequencing/solve_state.h"
#include "core/sequencing/stages.h"
#include "core/sequencing/torus_lift.h"

namespace taskseq::sequencing {

namespace {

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
  state.clock.Next("gtsp");
  TASKSEQ_ASSIGN_OR_RETURN(const std::vector<int> seed_order,
                           TaskSpaceClusterOrder(state, /*use_warm_start=*/true));
  if (SolvesInWindows(state)) {
    TASKSEQ_RETURN_IF_ERROR(CorrelateConsecutive(state, seed_order));
    state.clock.Next("gtsp");
  }
  const std::vector<int> seed_tour = BestConfigurationsForOrder(state, seed_order, {});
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
    correlation.k = std::max(1, correlation.k * 2);
    TASKSEQ_RETURN_IF_ERROR(CorrelatePairs(state, correlation));
    state.clock.Next("gtsp");
  }
}

// The method: configurations, roadmap, steps 1-3, lazy confirmation, step 4, confirmation
// with refined costs.
absl::Status RunTaskseq(SolveState& state) {
  TASKSEQ_RETURN_IF_ERROR(ComputeConfigurations(state, /*torus_copies=*/true));
  if (state.configs.reachable.empty()) return absl::OkStatus();
  TASKSEQ_RETURN_IF_ERROR(BuildRoadmap(state));
  TASKSEQ_RETURN_IF_ERROR(MakeEdgeCosts(state, UsesLazyCosts(state.options, state.space)));
  TASKSEQ_RETURN_IF_ERROR(ChooseTour(state));
  TASKSEQ_RETURN_IF_ERROR(ConfirmCheckedTour(state));
  TASKSEQ_RETURN_IF_ERROR(RefineTour(state, state.tour));
  return ConfirmRefinedTour(state);
}

// The stages of one method in the problem's joint space.
absl::StatusOr<SequencingResult> SolveStages(const Problem& problem,
                                             const SequencingOptions& options,
                                             const common::Termination& stop,
                                             const common::ProgressSink& progress) {
  SolveState state(problem, options, stop, progress);
  const absl::Status status =
      options.method == Method::kRoboTsp ? RunRoboTsp(state) : RunTaskseq(state);
  if (status.ok()) return TakeResult(state);
  // A spent time budget after a refined tour exists returns that tour, marked.
  if (absl::IsDeadlineExceeded(status) && state.tour_refined) {
    state.result.stop_reason = common::StopReason::kBudget;
    return TakeResult(state);
  }
  return status;
}

// Adds `earlier`'s stage times and collision checks to `result`'s: the work both took.
void AddWork(const SequencingResult& earlier, SequencingResult& result) {
  for (const StageTiming& t : earlier.timings) AddStageTime(result.timings, t.stage, t.seconds);
  result.stats.collision_checks += earlier.stats.collision_checks;
}

// At most this many legs are planned the long way round a joint for a winding torus tour.
constexpr int kLongWayPlans = 4;

// Lifts the torus tour `lifted` into `limits`; a leg sent the long way round is the straight
// motion when it is free at the validation resolution, else refined from it (repaired by a
// fresh plan, shortened). NotFound when the tour does not lift.
absl::Status LiftTorusTour(const Problem& problem, const SequencingOptions& options,
                           const common::Termination& stop, const common::ProgressSink& progress,
                           SequencingResult& lifted) {
  const kinematics::JointSpace& limits = problem.cell->joint_space();
  const collision::ConfigurationChecker& checker = problem.cell->checker();
  const collision::MotionChecker fine(limits, checker, options.validation_resolution);
  const refine::LegRefiner refiner(fine, RefineOptionsOf(options));
  const LegPlanner long_way =
      [&](int leg, const Eigen::VectorXd& q_from,
          const Eigen::VectorXd& q_to) -> absl::StatusOr<std::vector<Eigen::VectorXd>> {
    common::Report(progress, {"lift", 0, 1, lifted.cost,
                              absl::StrCat("the torus tour winds round a joint: leg ", leg,
                                           " planned the long way round")});
    if (fine.IsFree(q_from, q_to)) return std::vector<Eigen::VectorXd>{q_from, q_to};
    absl::StatusOr<refine::RefinedLeg> planned = refiner.Refine(
        {q_from, q_to}, common::DeriveSeed(options.seed, static_cast<uint64_t>(leg)), stop);
    if (!planned.ok()) return planned.status();
    return std::move(planned->path);
  };
  const auto start = std::chrono::steady_clock::now();
  const long checks_before = checker.num_checks();
  absl::StatusOr<bool> lifts =
      LiftIntoLimits(limits, problem.q_home, long_way, kLongWayPlans, lifted);
  AddStageTime(lifted.timings, "lift",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  lifted.stats.collision_checks += checker.num_checks() - checks_before;
  if (!lifts.ok()) return lifts.status();
  if (!*lifts) {
    common::Report(progress, {"lift", 1, 1, lifted.cost, "the torus tour does not lift"});
    return absl::NotFoundError("no collision-free tour: the torus tour does not lift");
  }
  return absl::OkStatus();
}

// Torus C-space: first the solve in a 2pi window of the limits (every configuration has a
// copy there), then the solve on the torus seeded with its order, its tour lifted into the
// limits. The cheaper of the two is the answer, so a wider range never costs more.
absl::StatusOr<SequencingResult> SolveOnTheTorus(const Problem& problem,
                                                 const SequencingOptions& options,
                                                 const common::Termination& stop,
                                                 const common::ProgressSink& progress,
                                                 const kinematics::JointSpace& torus) {
  const kinematics::JointSpace& limits = problem.cell->joint_space();
  const CellInSpace window_cell(*problem.cell, WindowSpace(limits, problem.q_home));
  Problem in_window = problem;
  in_window.cell = &window_cell;
  in_window.roadmap = nullptr;  // A shared roadmap spans the limits: its paths leave the window.
  absl::StatusOr<SequencingResult> window = SolveStages(in_window, options, stop, progress);
  if (!window.ok() && !absl::IsNotFound(window.status())) return window.status();
  const CellInSpace torus_cell(*problem.cell, torus);
  Problem on_torus = problem;
  on_torus.cell = &torus_cell;
  if (problem.q_home) on_torus.q_home = torus.Normalize(*problem.q_home);
  if (window.ok() && on_torus.warm_start_order.empty()) {
    for (const TourStop& s : window->stops) on_torus.warm_start_order.push_back(s.task_id);
  }
  absl::StatusOr<SequencingResult> lifted = SolveStages(on_torus, options, stop, progress);
  if (lifted.ok()) {
    const absl::Status lift = LiftTorusTour(problem, options, stop, progress, *lifted);
    // A time budget spent while lifting leaves the window's tour, marked.
    if (absl::IsDeadlineExceeded(lift) && window.ok()) {
      window->stop_reason = common::StopReason::kBudget;
      AddWork(*lifted, *window);
      return window;
    }
    if (!lift.ok() && !absl::IsNotFound(lift)) return lift;
    if (!lift.ok()) lifted = lift;
  }
  if (!window.ok()) return lifted;
  if (!lifted.ok() || lifted->cost >= window->cost) {
    if (lifted.ok()) AddWork(*lifted, *window);
    return window;
  }
  AddWork(*window, *lifted);
  return lifted;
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
  if (UsesLazyCosts(options, limits)) {
    if (std::optional<kinematics::JointSpace> torus = TorusSpace(limits)) {
      return SolveOnTheTorus(problem, options, stop, progress, *torus);
    }
  }
  return SolveStages(problem, options, stop, progress);
}

}  // namespace taskseq::sequencing
