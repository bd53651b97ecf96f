#pragma once

/// @file
/// An exact GTSP solver for small instances: dynamic programming over subsets of clusters
/// (Held-Karp lifted to clusters). Ground truth for tests; O(2^m * n^2) time.

#include "absl/status/statusor.h"

#include "core/gtsp/instance.h"
#include "core/gtsp/tour.h"

namespace taskseq::gtsp {

/// Most clusters SolveGtspExact accepts.
inline constexpr int kMaxExactClusters = 16;

/// The optimal tour. InvalidArgument beyond kMaxExactClusters clusters; NotFound when no
/// tour of finite cost exists.
absl::StatusOr<GtspTour> SolveGtspExact(const GtspInstance& instance);

}  // namespace taskseq::gtsp
