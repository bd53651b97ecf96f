#pragma once

/// @file
/// `taskseq model URDF`: what taskseq makes of a robot model (chain, limits, IK family,
/// collision geometry, tool pose at zero), to check a model before writing jobs for it.

#include <CLI/CLI.hpp>

namespace taskseq::client {

/// Registers the subcommand; its exit code goes to `exit_code` (2: the model is bad).
void AddModelCommand(CLI::App& app, int& exit_code);

}  // namespace taskseq::client
