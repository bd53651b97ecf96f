#pragma once

/// @file
/// What a GTSP solve returns.

#include <cstddef>
#include <vector>

#include "core/common/termination.h"

namespace taskseq::gtsp {

/// Counters of one solve.
struct GtspStats {
  long iterations = 0;          ///< Destroy-and-repair iterations, over all trials.
  int trials = 0;               ///< Cold trials run.
  double time_s = 0.0;          ///< Wall time of the solve.
  double time_to_best_s = 0.0;  ///< Wall time at which the returned tour was found.
  size_t memory_bytes = 0;      ///< Instance storage plus solver working memory.
  common::StopReason stop_reason = common::StopReason::kNone;  ///< kBudget: time ran out.
};

/// A closed tour: one vertex per cluster, in visiting order, and its cost.
struct GtspTour {
  std::vector<int> vertices;  ///< 0-based vertex ids; the tour returns to vertices[0].
  double cost = 0.0;          ///< Sum of the edge costs of the closed tour.
  GtspStats stats;
};

}  // namespace taskseq::gtsp
