#pragma once

/// @file
/// Step 1 of the method: task correlation. Each task's neighbourhood is the union of its
/// k nearest tasks and the tasks within radius r, under the pose distance of eq. (1).
/// Only correlated pairs get edges in the GTSP.

#include <utility>
#include <vector>

#include "absl/status/statusor.h"

#include "core/geometry/pose.h"

namespace taskseq::sequencing {

/// Parameters of the neighbourhood.
struct CorrelationOptions {
  int k = 8;            ///< k nearest neighbours; k >= n - 1 correlates all pairs.
  double radius = 0.0;  ///< Radius neighbours within d <= radius [m-equivalent]; 0 for none.
  double lambda = 0.0;  ///< Weight of the rotation term in eq. (1) [m^2/rad^2].
  /// More correlated pairs than this is ResourceExhausted, found before they are all listed
  /// (a wide radius over thousands of tasks); 0: no bound.
  long max_pairs = 0;
};

/// One task as correlation sees it: its target frame and whether its rotation matters.
struct CorrelationTask {
  geometry::Pose X_WK;
  bool position_only = false;  ///< If set, eq. (1) uses e_t alone for pairs with this task.
};

/// The symmetric neighbour relation between tasks.
struct TaskCorrelation {
  /// neighbours[i]: the tasks correlated with i, ascending, never i itself. Symmetric:
  /// j is in neighbours[i] exactly when i is in neighbours[j].
  std::vector<std::vector<int>> neighbours;

  /// Number of unordered correlated pairs.
  size_t num_pairs() const;

  /// The unordered pairs (i < j), sorted.
  std::vector<std::pair<int, int>> Pairs() const;

  /// The connected components of the relation: a tour through every task along correlated
  /// pairs needs the tasks in one.
  int NumComponents() const;
};

/// eq. (1) between two tasks, with the rotation term dropped if either is position-only.
double TaskDistance(const CorrelationTask& a, const CorrelationTask& b, double lambda);

/// Correlates `tasks` with a k-d tree on positions, using e_t <= d to bound the search.
/// O(n log n) for bounded neighbourhoods. InvalidArgument for negative or non-finite options,
/// ResourceExhausted past options.max_pairs.
absl::StatusOr<TaskCorrelation> CorrelateTasks(const std::vector<CorrelationTask>& tasks,
                                               const CorrelationOptions& options);

/// The O(n^2) definition, for tests and benchmarks. Same result as CorrelateTasks.
absl::StatusOr<TaskCorrelation> CorrelateTasksBruteForce(const std::vector<CorrelationTask>& tasks,
                                                         const CorrelationOptions& options);

}  // namespace taskseq::sequencing
