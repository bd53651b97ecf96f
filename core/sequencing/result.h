#pragma once

/// @file
/// What a sequencing solve returns.

#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/common/termination.h"

namespace taskseq::sequencing {

/// A stop of the tour: a task (or home), with the configuration chosen for it.
struct TourStop {
  std::string task_id;  ///< "home" for the home configuration.
  int task_index = -1;  ///< Index into Problem::tasks; -1 for home.
  Eigen::VectorXd q;
};

/// The motion from stop `from` to the next stop.
struct Leg {
  int from = 0;
  int to = 0;
  std::vector<Eigen::VectorXd> path;  ///< Dense, collision-free, within the limits.
  double cost = 0.0;                  ///< Its joint-space length [rad].
  double estimated_cost = 0.0;        ///< What edge-cost estimation predicted [rad].
};

/// A task that cannot be visited, and why.
struct UnreachableTask {
  std::string task_id;
  std::string reason;
};

/// Wall time of one stage.
struct StageTiming {
  std::string stage;
  double seconds = 0.0;
};

/// Adds `seconds` to `stage`'s entry of `timings`, appending one when it has none.
inline void AddStageTime(std::vector<StageTiming>& timings, const std::string& stage,
                         double seconds) {
  const auto it = std::find_if(timings.begin(), timings.end(),
                               [&](const StageTiming& t) { return t.stage == stage; });
  if (it != timings.end()) {
    it->seconds += seconds;
  } else {
    timings.push_back({stage, seconds});
  }
}

/// Sizes and counts of one solve.
struct SequencingStats {
  int tasks = 0;
  int reachable_tasks = 0;
  int configurations = 0;
  long correlated_task_pairs = 0;
  long configuration_pairs = 0;
  int roadmap_nodes = 0;
  long collision_checks = 0;
  int confirmation_rounds = 0;
  double estimated_tour_cost = 0.0;  ///< The GTSP's cost on estimated edge costs [rad].
  /// The most memory the solve's large structures were estimated to hold at once [bytes]
  /// (what SequencingOptions::memory_limit_bytes is compared with).
  double estimated_peak_memory_bytes = 0.0;
};

/// The tour, closed: legs[i] joins stops[i] and stops[(i + 1) % n].
struct SequencingResult {
  std::vector<TourStop> stops;
  std::vector<Leg> legs;
  double cost = 0.0;  ///< Sum of the legs' costs [rad]: the paper's measure.
  std::vector<UnreachableTask> unreachable;
  std::vector<StageTiming> timings;
  SequencingStats stats;
  /// kBudget: a time limit bound (the solve's deadline after a tour existed, or a safety
  /// limit of the GTSP or a fresh plan), so the same seed may give another tour.
  common::StopReason stop_reason = common::StopReason::kNone;
};

}  // namespace taskseq::sequencing
