#pragma once

/// @file
/// The RoboTSP baseline (Suarez-Ruiz et al. 2018) on the same stages as ours: a task-space
/// TSP, then one configuration per task for that order (no torus copies), its legs estimated
/// on the roadmap and refined.

#include "absl/status/status.h"

#include "core/sequencing/solve_state.h"

namespace taskseq::sequencing {

/// RoboTSP up to refinement on `state`: its tour there, every leg checked on the roadmap
/// (empty when no task is reachable).
absl::Status ChooseRoboTspTour(SolveState& state);

}  // namespace taskseq::sequencing
