#pragma once

/// @file
/// A large GTSP improved window by window: a window is a ball of clusters in the edge graph
/// (neighbouring tasks), the tour's runs outside it are fixed, and the small instance that
/// re-chooses and re-orders the window's clusters between those runs is searched. The
/// search then costs the same per window however many clusters the tour has. Used for jobs
/// of hundreds of tasks and more, from the task-space seed.

#include <memory>
#include <vector>

#include "absl/status/statusor.h"

#include "core/common/memory_budget.h"
#include "core/common/progress.h"
#include "core/common/termination.h"
#include "core/gtsp/instance.h"
#include "core/gtsp/solver.h"
#include "core/gtsp/tour.h"

namespace taskseq::sequencing {

/// How a tour is cut into windows and how often they are swept.
struct GtspWindowOptions {
  /// Most clusters in one window.
  int max_clusters = 100;
  /// Most vertices in one window: its dense cost matrix holds this many squared.
  int max_vertices = 2048;
  /// Sweeps over all windows at most; they stop early when one improves nothing.
  int max_sweeps = 3;
  /// Search iterations per cluster of a window; 0 for the mode's own budget.
  int iterations_per_cluster = 0;
  /// Clusters to centre the windows on, in order, when only a few places of the tour
  /// changed; one already in an earlier window of the sweep is passed over. Empty: every
  /// (max_clusters / 2)-th cluster of the tour, shifted each sweep.
  std::vector<int> centres;
};

/// Whether `clusters` on `num_vertices` vertices is large enough to be solved in windows:
/// more clusters than two windows hold, and too many vertices for one dense matrix.
bool WantsWindows(const std::vector<std::vector<int>>& clusters, int num_vertices,
                  const GtspWindowOptions& windows);

/// The graph windows are cut from, built once for a set of edges: every edge both ways by
/// vertex, and the clusters each cluster shares an edge with. Its costs are read from the
/// edge list it is solved with, which must hold the same edges in the same order.
class WindowGraph {
 public:
  /// What the graph holds; defined where it is read.
  struct Parts;

  /// The graph of `clusters` on `num_vertices` vertices joined by `edges` (symmetric), charged
  /// to `memory` while it lives. InvalidArgument for a vertex out of range or in two clusters.
  static absl::StatusOr<WindowGraph> Build(const std::vector<std::vector<int>>& clusters,
                                           int num_vertices,
                                           const std::vector<gtsp::GtspEdge>& edges,
                                           common::MemoryBudget& memory);

  WindowGraph();
  WindowGraph(WindowGraph&&) noexcept;
  WindowGraph& operator=(WindowGraph&&) noexcept;
  ~WindowGraph();

  /// The number of edges it was built on.
  size_t num_edges() const;

 private:
  friend absl::StatusOr<gtsp::GtspTour> SolveGtspInWindows(
      const WindowGraph& graph, const std::vector<gtsp::GtspEdge>& edges,
      const std::vector<int>& tour, const gtsp::GtspOptions& options,
      const GtspWindowOptions& windows, common::MemoryBudget& memory,
      const common::Termination& stop, const common::ProgressSink& progress);

  std::unique_ptr<Parts> parts_;
  common::ScopedCharge charge_;
};

/// Improves `tour` (one vertex of every cluster, cyclic) on the symmetric `edges` (an edge
/// not listed is missing), window by window: a window is a breadth-first ball of clusters
/// joined by edges, centred on windows.centres or every (max_clusters / 2)-th cluster of
/// the tour; its clusters
/// are re-chosen and re-ordered between the tour's fixed runs outside it (which may be
/// re-ordered too) by gtsp::SolveGtsp with `options` (its seed derived per window, its time
/// limit a safety stop for each window's search, so that iterations bound the whole; the
/// start cluster never expanded in a ball), and the result kept when cheaper. `stop` ends
/// it between windows and within one. The returned tour starts in options.start_cluster when that
/// is set. The edges' adjacency and each window's matrix are charged to `memory` (the edge
/// list is the caller's).
/// NotFound when the tour still misses an edge; InvalidArgument when `tour` is not a tour of
/// `clusters`.
absl::StatusOr<gtsp::GtspTour> SolveGtspInWindows(
    const std::vector<std::vector<int>>& clusters, int num_vertices,
    const std::vector<gtsp::GtspEdge>& edges, const std::vector<int>& tour,
    const gtsp::GtspOptions& options, const GtspWindowOptions& windows,
    common::MemoryBudget& memory, const common::Termination& stop,
    const common::ProgressSink& progress);

/// The same on a graph built before (so that repeated solves on costs that change share it);
/// `edges` must be the ones it was built on, in that order, costs as they are now.
/// InvalidArgument when their number differs.
absl::StatusOr<gtsp::GtspTour> SolveGtspInWindows(
    const WindowGraph& graph, const std::vector<gtsp::GtspEdge>& edges,
    const std::vector<int>& tour, const gtsp::GtspOptions& options,
    const GtspWindowOptions& windows, common::MemoryBudget& memory, const common::Termination& stop,
    const common::ProgressSink& progress);

}  // namespace taskseq::sequencing
