#pragma once

/// @file
/// The state the stages of a solve share: the problem and its options, the configurations
/// and clusters, the edge costs, the refined legs, the tour, the memory budget, the result
/// being filled in (stats, timings, unreachable tasks) and the stage clock.

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/collision/motion_checker.h"
#include "core/common/memory_budget.h"
#include "core/common/progress.h"
#include "core/common/termination.h"
#include "core/gtsp/solver.h"
#include "core/refine/leg_refiner.h"
#include "core/roadmap/edge_cost_oracle.h"
#include "core/roadmap/roadmap.h"
#include "core/sequencing/gtsp_windows.h"
#include "core/sequencing/problem.h"
#include "core/sequencing/result.h"

namespace taskseq::sequencing {

/// Configurations of the problem: per task (its cluster) and, optionally, home.
struct Configurations {
  std::vector<Eigen::VectorXd> qs;
  std::vector<int> task_of;               ///< Task index per configuration; -1 for home.
  std::vector<std::vector<int>> of_task;  ///< Configurations per task index.
  std::vector<int> reachable;             ///< Task indices with configurations.
  int home = -1;                          ///< Index into qs; -1: no home.
};

/// A leg between two configurations, by their tasks (indices; -1 for home) and joint values.
struct ConfigurationLeg {
  int task_from = -1;
  int task_to = -1;
  Eigen::VectorXd q_from;
  Eigen::VectorXd q_to;
};

/// How step 4 refines legs under `options`.
refine::LegRefineOptions RefineOptionsOf(const SequencingOptions& options);

/// Wall time per stage into a timing list; a stage entered again adds to its first entry.
class StageClock {
 public:
  explicit StageClock(std::vector<StageTiming>& timings) : timings_(timings) {}
  /// Ends the current stage (if any) and starts `stage` ("" starts none).
  void Next(const std::string& stage);

 private:
  std::vector<StageTiming>& timings_;
  std::string current_;
  std::chrono::steady_clock::time_point start_;
};

/// The closed tour `tour`'s legs in order, each as its pair key.
std::vector<roadmap::PairKey> LegKeys(const std::vector<int>& tour);

/// Everything the stages read and write. One per solve; not thread-safe.
struct SolveState {
  SolveState(const Problem& problem, const SequencingOptions& options,
             const common::Termination& stop, common::ProgressSink progress);
  SolveState(const SolveState&) = delete;
  SolveState& operator=(const SolveState&) = delete;

  /// Sends a progress event.
  void Report(const std::string& stage, double done, double total, double best,
              const std::string& message = "") const;

  const Problem& problem;
  const SequencingOptions& options;
  const common::Termination stop;  ///< A copy: it shares the caller's state.
  const common::ProgressSink progress;
  const kinematics::JointSpace& space;

  common::MemoryBudget memory;
  SequencingResult result;
  StageClock clock;
  long checks_at_start = 0;

  Configurations configs;
  /// One cluster per reachable task (configuration indices), home last.
  std::vector<std::vector<int>> clusters;
  int home_cluster = -1;

  const roadmap::Roadmap* roadmap = nullptr;  ///< The problem's, or own_roadmap.
  std::unique_ptr<roadmap::Roadmap> own_roadmap;
  collision::MotionChecker motion;  ///< At the estimation resolution.
  collision::MotionChecker fine;    ///< At the validation resolution.
  std::unique_ptr<roadmap::EdgeCostOracle> edge_costs;
  bool lazy = false;              ///< edge_costs are lazy (the GTSP runs fast on bounds).
  double charged_pairs = 0.0;     ///< Configuration pairs charged to the budget so far.
  int correlated_components = 0;  ///< Connected components of the last task correlation.
  refine::LegRefiner refiner;
  std::map<roadmap::PairKey, refine::RefinedLeg> refined;  ///< Paths from first to second.
  /// The GTSP's edges, one per added pair in key order, costs refreshed for each solve.
  std::vector<gtsp::GtspEdge> gtsp_edges;
  /// The windows' graph of those edges, once built; rebuilt when pairs are added.
  std::optional<WindowGraph> window_graph;
  /// The solver of the whole instance on those edges when it is dense, once built, and the
  /// memory charged for it: a re-solve sets only the costs that changed. Rebuilt when pairs
  /// are added.
  std::optional<gtsp::GtspSolver> gtsp_solver;
  common::ScopedCharge gtsp_solver_charge;

  /// Legs another solve of the cell found dearer than their joint distance, where its
  /// motions are this solve's: checked before the first GTSP solve (see CheckRaisedLegs).
  std::vector<ConfigurationLeg> raised_elsewhere;
  /// Cold trials of the first whole-instance GTSP solve in fast mode, when above the mode's.
  int first_solve_cold_trials = 0;

  std::vector<int> tour;  ///< Configuration indices; refined once `tour_refined`.
  bool tour_refined = false;
};

}  // namespace taskseq::sequencing
