#pragma once

/// @file
/// A short closed tour through points in space (the Euclidean TSP): RoboTSP's task-space tour,
/// and the seed of ours. Sparse: each point looks only at its nearest neighbours, so memory
/// and time grow with the point count, not its square.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "absl/status/statusor.h"
#include "core/common/termination.h"

namespace taskseq::geometry {

/// How hard SolvePointTour searches. Bounded by counts, not time: a seed gives one tour.
struct PointTourOptions {
  /// Nearest neighbours each point tries moves with.
  int neighbours = 10;
  /// Perturbations (double bridges of nearby segments) of the iterated local search, per
  /// point; at most max_kicks in all.
  int kicks_per_point = 50;
  long max_kicks = 50000;
  uint64_t seed = 1;
};

/// The points' indices in tour order, starting at `start` (or 0 when negative): a greedy
/// nearest-neighbour tour improved by 2-opt and Or-opt moves over neighbour lists, then by
/// iterated local search. Cancelled: the stop's status.
absl::StatusOr<std::vector<int>> SolvePointTour(const std::vector<Eigen::Vector3d>& points,
                                                int start, const PointTourOptions& options,
                                                const common::Termination& stop);

/// The length of the closed tour `order` through `points`.
double ClosedTourLength(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& order);

}  // namespace taskseq::geometry
