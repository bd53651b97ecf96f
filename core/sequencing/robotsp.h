#pragma once

/// @file
/// The RoboTSP baseline (Suarez-Ruiz et al. 2018) on the same stages as ours: a task-space
/// TSP, then one configuration per task for that order (no torus copies), its legs estimated
/// on the roadmap and refined.

#include "absl/status/status.h"

#include "core/sequencing/solve_state.h"

namespace taskseq::sequencing {

/// Runs RoboTSP on `state`, leaving its refined tour there.
absl::Status RunRoboTsp(SolveState& state);

}  // namespace taskseq::sequencing
