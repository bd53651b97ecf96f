#pragma once

/// @file
/// SVG plots of a solved job. Planar jobs get the seed paper's Fig. 2: task space
/// (obstacles, reached and unreachable tasks, the arm at each stop, the tour) beside joint
/// space (C-space obstacles, every 2pi copy of every configuration, the tour).

#include <string>

#include "server/job.h"

namespace taskseq::client {

/// The SVG document.
std::string PlotSvg(const server::LoadedJob& job, const sequencing::SequencingResult& result);

}  // namespace taskseq::client
