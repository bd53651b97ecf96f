#pragma once

/// @file
/// A solve's progress as the API streams it. The core reports each stage's own fraction,
/// and stages come again (GTSP after lazy edge checks, a confirmation round, the torus
/// pass after the window's);
/// a client drawing a bar needs one fraction for the whole solve that only grows, and the
/// best tour's cost only once there is a tour.

#include <mutex>
#include <optional>

#include "core/common/progress.h"
#include "taskseq/v1/planner_service.pb.h"

namespace taskseq::server {

/// Turns one solve's core progress events into API events. Thread-safe: stages report
/// from their workers.
class SolveProgress {
 public:
  /// For the solve of `revision` (0: a workspace's roadmap build).
  explicit SolveProgress(int revision) : revision_(revision) {}

  /// The event with its overall fraction and best cost. Overall: each stage has a band of
  /// [0, 1] in the method's order (roadmap, ik, correlation, edge costs, gtsp, refine, lift,
  /// confirm), and a solve's passes share [0, 1] equally; a stage that comes again holds
  /// the fraction where it was, so it never falls, and "done" is 1. A guide, not a time
  /// estimate: the stages' shares of the time differ from job to job.
  v1::Progress Next(const common::ProgressEvent& event);

 private:
  const int revision_;
  std::mutex mutex_;
  double overall_ = 0.0;
  std::optional<double> best_cost_;
};

}  // namespace taskseq::server
