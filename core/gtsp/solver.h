#pragma once

/// @file
/// Step 3 of the method: a large-neighbourhood-search GTSP heuristic in the style of GLNS
/// (Smith & Imeson, Computers & Operations Research 87, 2017): destroy-and-repair with
/// worst / distance / segment removal and unified random insertion, simulated-annealing
/// acceptance, adaptive heuristic weights, cold trials and warm restarts, and local search
/// (exact vertex re-optimisation for a fixed cluster order, move-to-best-position, 2-opt).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"

#include "core/common/progress.h"
#include "core/common/termination.h"
#include "core/gtsp/instance.h"
#include "core/gtsp/tour.h"

namespace taskseq::gtsp {

/// Effort presets: trial counts, iterations per restart (per cluster) and removal sizes.
enum class GtspMode {
  kFast,      ///< 2 cold trials x 2 warm restarts, short trials.
  kDefault,   ///< GLNS-like default: 4 cold trials (16 above 100 clusters) x 3 restarts.
  kThorough,  ///< 10 cold trials (20 above 100 clusters) x 5 warm restarts, long trials.
};

/// Most cold trials a solve may ask for: each keeps a tour, so the count bounds memory.
inline constexpr int kMaxColdTrials = 1000;

/// Options of SolveGtsp.
struct GtspOptions {
  GtspMode mode = GtspMode::kDefault;
  /// Seed: the same seed gives the same tour, whatever the thread count or machine load,
  /// as long as the time limit is not what stops the search.
  uint64_t seed = 1;
  /// Wall-clock cap [s]. The search normally ends on its iteration budget; this bounds it.
  double time_limit_s = std::numeric_limits<double>::infinity();
  /// Cap on destroy-and-repair iterations over all trials; 0 for none beyond the mode's.
  long max_iterations = 0;
  /// Cold trials, replacing the mode's count when > 0 (at most kMaxColdTrials). A warm start
  /// seeds trial 0, so 1 gives a pure local re-solve around it.
  int cold_trials = 0;
  /// When >= 0, the returned tour starts in this cluster (e.g. the home configuration).
  int start_cluster = -1;
  /// A tour to start from, e.g. the previous solution after a small change: vertices of
  /// unknown or repeated clusters are dropped and missing clusters inserted cheapest-first.
  std::vector<int> warm_start;
  /// Worker threads for independent trials; 0 means all cores. Results do not depend on it.
  int num_threads = 0;
};

/// Solves `instance`. Returns the best tour found, with stats; stats.stop_reason is kBudget
/// if the time limit ended the search and kCancelled if `stop` was cancelled (then the
/// best tour so far is returned; cancellation is honoured within milliseconds). NotFound if
/// no tour of finite cost was found; InvalidArgument for bad options.
/// `progress` receives events with stage "gtsp", done/total = the fraction of the
/// iteration budget, and the best cost so far; it may be called from worker threads.
absl::StatusOr<GtspTour> SolveGtsp(const GtspInstance& instance, const GtspOptions& options,
                                   const common::Termination& stop = common::Termination(),
                                   const common::ProgressSink& progress = {});

/// A solver bound to one instance, for solves between which some of its costs change (a lazy
/// loop's re-solves): the search's view of the costs (a copy with missing edges priced, bounds
/// per cluster, neighbour lists) is built once and mended where costs change, not rebuilt.
class GtspSolver {
 public:
  /// A solver of `instance`; the search's view of it is built here.
  explicit GtspSolver(GtspInstance instance);

  /// The same, stopping when `stop` trips while the view is built (a dense view of a few
  /// thousand vertices takes a few hundred ms): then Cancelled or DeadlineExceeded.
  static absl::StatusOr<GtspSolver> Create(GtspInstance instance, const common::Termination& stop);
  GtspSolver(GtspSolver&&) noexcept;
  GtspSolver& operator=(GtspSolver&&) noexcept;
  GtspSolver(const GtspSolver&) = delete;
  GtspSolver& operator=(const GtspSolver&) = delete;
  ~GtspSolver();

  /// The instance, with its costs as they are now.
  const GtspInstance& instance() const;

  /// GtspInstance::SetSymmetricCosts on the instance (the same errors), and the search's view
  /// mended: after it, every solve is the one SolveGtsp gives on a new instance of these costs.
  absl::Status SetSymmetricCosts(const std::vector<GtspEdge>& edges);

  /// SolveGtsp(instance(), options, stop, progress).
  absl::StatusOr<GtspTour> Solve(const GtspOptions& options,
                                 const common::Termination& stop = common::Termination(),
                                 const common::ProgressSink& progress = {}) const;

  /// Bytes held by the instance and the search's view of it.
  size_t memory_bytes() const;

 private:
  struct Parts;
  explicit GtspSolver(std::unique_ptr<Parts> parts);
  std::unique_ptr<Parts> parts_;
};

}  // namespace taskseq::gtsp
