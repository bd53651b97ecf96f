#pragma once

/// @file
/// `taskseq gtsp FILE.gtsp`: solve a GTSP-LIB instance with the core solver.

#include <CLI/CLI.hpp>

namespace taskseq::client {

/// Adds the `gtsp` subcommand to `app`; its callback sets `exit_code`.
void AddGtspCommand(CLI::App& app, int& exit_code);

}  // namespace taskseq::client
