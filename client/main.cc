// taskseq: the command-line interface.

#include <cstdio>

#include <CLI/CLI.hpp>

#include "core/taskseq_core.h"

int main(int argc, char** argv) {
  CLI::App app{"taskseq: robotic task sequencing in torus C-space"};
  app.require_subcommand(1);
  CLI::App* version = app.add_subcommand("version", "Print the version");
  version->callback([] { std::printf("taskseq %s\n", std::string(taskseq::Version()).c_str()); });
  CLI11_PARSE(app, argc, argv);
  return 0;
}
