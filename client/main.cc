// taskseq: the command-line interface.

#include <cstdio>
#include <exception>
#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "client/gtsp_command.h"
#include "client/model_command.h"
#include "client/service_commands.h"
#include "client/solve_command.h"
#include "core/taskseq_core.h"

namespace {

int Run(int argc, char** argv) {
  // The in-process service logs each request; at a terminal only its warnings matter.
  spdlog::set_default_logger(spdlog::stderr_color_mt("taskseq"));
  spdlog::set_level(spdlog::level::warn);
  CLI::App app{"taskseq: robotic task sequencing in torus C-space"};
  app.require_subcommand(1);
  int exit_code = 0;
  app.add_subcommand("version", "Print the version")->callback([] {
    std::printf("taskseq %s\n", std::string(taskseq::Version()).c_str());
  });
  taskseq::client::AddGtspCommand(app, exit_code);
  taskseq::client::AddModelCommand(app, exit_code);
  taskseq::client::AddSolveCommand(app, exit_code);
  taskseq::client::AddServiceCommands(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  // Nothing may escape as a crash: a last resort, the core itself returns errors as values.
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "taskseq: internal error: %s\n", e.what());
    return 3;
  }
}
