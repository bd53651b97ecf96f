#pragma once

/// @file
/// A symmetric GTSP instance from an edge list, stored the way it searches fastest, and
/// charged to a job's memory budget before it is built.

#include <vector>

#include "absl/status/statusor.h"

#include "core/common/memory_budget.h"
#include "core/common/termination.h"
#include "core/gtsp/instance.h"

namespace taskseq::gtsp {

/// An instance and the memory charge it holds (released when it goes).
struct ChargedInstance {
  GtspInstance instance;
  common::ScopedCharge charge;
};

/// The instance on `num_vertices` vertices whose listed edges cost the same both ways:
/// up to 4096 vertices a dense matrix (at most 128 MiB, faster to search), beyond that
/// adjacency lists. The instance and the solver's copy of it are charged to `memory` first
/// (ResourceExhausted naming them, nothing built, when they would not fit). Building a
/// matrix stops when `stop` trips (Cancelled or DeadlineExceeded).
absl::StatusOr<ChargedInstance> BuildSymmetricInstance(
    std::vector<std::vector<int>> clusters, int num_vertices, const std::vector<GtspEdge>& edges,
    common::MemoryBudget& memory, const common::Termination& stop = common::Termination());

}  // namespace taskseq::gtsp
