#pragma once

/// @file
/// `taskseq workspace create|list|delete`, `taskseq health` and `taskseq info`: the
/// service's other calls, on a remote server or in process.

#include <CLI/CLI.hpp>

namespace taskseq::client {

/// Adds the commands to `app`; they set `exit_code`.
void AddServiceCommands(CLI::App& app, int& exit_code);

}  // namespace taskseq::client
