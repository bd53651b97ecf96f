#pragma once

/// @file
/// The method end to end (the seed paper's Algorithm 2, plus lazy confirmation):
///   IK of every task -> torus copies -> collision filter -> (1) task correlation ->
///   (2) edge-cost estimation on the lazy RGG -> (3) GTSP -> (4) refinement (shortcut,
///   STOMP, fine validation) -> lazy confirmation: the tour's estimated edge costs are
///   replaced by refined ones and the GTSP re-solved, warm, until the tour is stable.
/// The RoboTSP baseline shares everything but steps 1-3: a task-space TSP, then the best
/// configuration per task for that order (robotsp.h). The stages are in stages.h.

#include "absl/status/statusor.h"

#include "core/common/progress.h"
#include "core/common/termination.h"
#include "core/sequencing/problem.h"
#include "core/sequencing/result.h"

namespace taskseq::sequencing {

/// InvalidArgument, naming the field, for a problem no solve can take: no cell, empty,
/// reserved ("home") or duplicate task ids, a home outside the limits or in collision.
absl::Status ValidateProblem(const Problem& problem);

/// Solves `problem`. Unreachable tasks are reported in the result, never an error.
/// InvalidArgument for bad input (duplicate task ids, a home configuration outside the
/// limits or in collision); Cancelled when `stop` is cancelled; DeadlineExceeded when its
/// deadline passes before a refined tour exists (after, that tour is returned with
/// stop_reason kBudget, as it is when a wall-clock safety limit bound); NotFound when no
/// collision-free tour was found; ResourceExhausted, naming the structure, when its
/// estimated memory would pass options.memory_limit_bytes. Progress stages: "ik",
/// "correlation", "roadmap", "edge costs", "gtsp", "refine", "confirm".
absl::StatusOr<SequencingResult> Solve(const Problem& problem, const SequencingOptions& options,
                                       const common::Termination& stop = {},
                                       const common::ProgressSink& progress = {});

}  // namespace taskseq::sequencing
