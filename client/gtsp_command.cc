#include "client/gtsp_command.h"

#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "core/gtsp/gtsplib_io.h"
#include "core/gtsp/solver.h"

namespace taskseq::client {

namespace {

struct GtspArgs {
  std::string file;
  double time_limit_s = std::numeric_limits<double>::infinity();
  uint64_t seed = 1;
  std::string tour_out;
  std::string mode = "default";
  int threads = 0;
  int cold_trials = 0;
  bool json = false;
};

int RunGtsp(const GtspArgs& args) {
  auto problem = gtsp::ReadGtsplibFile(args.file);
  if (!problem.ok()) {
    std::fprintf(stderr, "taskseq gtsp: %s\n", std::string(problem.status().message()).c_str());
    return 2;
  }
  gtsp::GtspOptions options;
  options.seed = args.seed;
  options.time_limit_s = args.time_limit_s;
  options.num_threads = args.threads;
  options.cold_trials = args.cold_trials;
  options.mode = args.mode == "fast"       ? gtsp::GtspMode::kFast
                 : args.mode == "thorough" ? gtsp::GtspMode::kThorough
                                           : gtsp::GtspMode::kDefault;
  auto tour = gtsp::SolveGtsp(problem->instance, options);
  if (!tour.ok()) {
    std::fprintf(stderr, "taskseq gtsp: %s\n", std::string(tour.status().message()).c_str());
    return 1;
  }
  if (!args.tour_out.empty()) {
    std::ofstream out(args.tour_out);
    gtsp::WriteGtspTour(problem->name, tour->vertices, tour->cost, out);
    if (!out) {
      std::fprintf(stderr, "taskseq gtsp: --tour-out %s: cannot write the file\n",
                   args.tour_out.c_str());
      return 2;
    }
  }
  if (args.json) {
    nlohmann::json j;
    j["name"] = problem->name;
    j["cost"] = tour->cost;
    j["time_s"] = tour->stats.time_s;
    j["seed"] = args.seed;
    nlohmann::json vertices = nlohmann::json::array();
    for (int v : tour->vertices) vertices.push_back(v + 1);
    j["tour"] = vertices;
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%s: cost %.17g, %d sets, %.3f s (best found at %.3f s, %ld iterations%s)\n",
                problem->name.c_str(), tour->cost, problem->instance.num_clusters(),
                tour->stats.time_s, tour->stats.time_to_best_s, tour->stats.iterations,
                tour->stats.stop_reason == common::StopReason::kBudget ? ", time limit hit" : "");
  }
  return 0;
}

}  // namespace

void AddGtspCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<GtspArgs>();
  CLI::App* cmd = app.add_subcommand("gtsp", "Solve a GTSP-LIB instance");
  cmd->add_option("file", args->file, "GTSP-LIB file (.gtsp)")->required();
  cmd->add_option("--time-limit", args->time_limit_s, "Wall-clock cap in seconds")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", args->seed, "Random seed (same seed, same tour)");
  cmd->add_option("--tour-out", args->tour_out, "Write the tour as a TOUR_SECTION file");
  cmd->add_option("--mode", args->mode, "Effort: fast, default or thorough")
      ->check(CLI::IsMember({"fast", "default", "thorough"}));
  cmd->add_option("--threads", args->threads, "Worker threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--cold-trials", args->cold_trials,
                  "Independent trials; the best wins (0: the mode's count)")
      ->check(CLI::Range(0, gtsp::kMaxColdTrials));
  cmd->add_flag("--json", args->json, "Print one JSON object on stdout");
  cmd->callback([args, &exit_code] { exit_code = RunGtsp(*args); });
}

}  // namespace taskseq::client
