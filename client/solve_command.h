#pragma once

/// @file
/// `taskseq solve JOB.json`: solve a job and report it.

#include <CLI/CLI.hpp>

namespace taskseq::client {

/// Adds the `solve` subcommand to `app`; its callback sets `exit_code`.
void AddSolveCommand(CLI::App& app, int& exit_code);

}  // namespace taskseq::client
