// GTSP-LIB quality and time: every instance of ../shared/data/gtsplib, several seeds each.
// Beside ours, in the same run, a classical baseline (random-order cheapest insertion, then
// local search: one "fast"-mode trial); and, as published data with their source, GLNS's
// default mode (bench/data/glns_reference.tsv is ../shared/data/gtsplib/GLNS_REFERENCE.tsv).
//   build/bench/gtsp_bench [--seeds 5] [--mode default|fast|thorough] [--filter NAME]
//                          [--min-sets N] [--max-sets N] [--threads N]

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/gtsp/gtsplib_io.h"
#include "core/gtsp/solver.h"

namespace {

using taskseq::gtsp::GtspMode;
using taskseq::gtsp::GtspOptions;

struct Reference {
  double best_known = 0.0;
  double glns_gap_pct = NAN;
  double glns_time_s = NAN;
};

std::map<std::string, Reference> ReadReferences(const std::string& dir) {
  std::map<std::string, Reference> refs;
  std::ifstream optima(dir + "/OPTIMA.tsv");
  std::string line;
  std::getline(optima, line);
  while (std::getline(optima, line)) {
    std::istringstream in(line);
    std::string name;
    int nodes = 0;
    int sets = 0;
    double best = 0.0;
    in >> name >> nodes >> sets >> best;
    refs[name].best_known = best;
  }
  std::ifstream glns(std::string(TASKSEQ_SOURCE_DIR) + "/bench/data/glns_reference.tsv");
  while (std::getline(glns, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("name", 0) == 0) continue;
    std::istringstream in(line);
    std::string name;
    double v[11];
    in >> name;
    for (double& x : v) in >> x;
    // Columns: best, julia mean/sd/gap/hits/time, cpp mean/sd/gap/hits/time.
    refs[name].glns_gap_pct = v[8];
    refs[name].glns_time_s = v[10];
  }
  return refs;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape): a benchmark may abort
  int seeds = 5;
  std::string mode_name = "default";
  std::string filter;
  int max_sets = 1 << 30;
  int min_sets = 0;
  int threads = 0;
  CLI::App app{"gtsp_bench: GTSP-LIB quality and time, beside a baseline and GLNS's figures"};
  app.add_option("--seeds", seeds, "Seeds per instance (1..N)")->check(CLI::Range(1, 1000));
  app.add_option("--mode", mode_name, "Effort: fast, default or thorough")
      ->check(CLI::IsMember({"fast", "default", "thorough"}));
  app.add_option("--filter", filter, "Only instances whose name contains this");
  app.add_option("--min-sets", min_sets, "Only instances of at least this many sets")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-sets", max_sets, "Only instances of at most this many sets")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--threads", threads, "Worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  CLI11_PARSE(app, argc, argv);
  const GtspMode mode = mode_name == "fast"       ? GtspMode::kFast
                        : mode_name == "thorough" ? GtspMode::kThorough
                                                  : GtspMode::kDefault;
  const std::string dir = std::string(TASKSEQ_SHARED_DIR) + "/data/gtsplib";
  const auto refs = ReadReferences(dir);

  std::vector<std::pair<int, std::string>> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".gtsp") continue;
    const std::string name = entry.path().stem().string();
    if (!filter.empty() && name.find(filter) == std::string::npos) continue;
    files.emplace_back(std::atoi(name.c_str()), entry.path().string());
  }
  std::sort(files.begin(), files.end());

  std::printf(
      "GTSP-LIB, mode %s, %d seeds per instance, ours beside a same-run baseline "
      "(one fast trial of cheapest insertion + local search) and GLNS's published "
      "default mode\n\n",
      mode_name.c_str(), seeds);
  std::printf("%-11s %4s %9s | %11s %9s %7s %5s %7s | %7s %7s | %7s %7s\n", "instance", "sets",
              "best", "ours mean", "ours best", "gap %", "hits", "time s", "base %", "t ratio",
              "GLNS %", "GLNS s");
  std::vector<double> gaps;
  std::vector<double> base_gaps;
  int within_half = 0;
  for (const auto& [sets, path] : files) {
    if (sets > max_sets || sets < min_sets) continue;
    auto problem = taskseq::gtsp::ReadGtsplibFile(path);
    if (!problem.ok()) {
      std::printf("%s: %s\n", path.c_str(), std::string(problem.status().message()).c_str());
      return 1;
    }
    const std::string name = std::filesystem::path(path).stem().string();
    const Reference ref = refs.count(name) ? refs.at(name) : Reference{};
    double sum = 0.0;
    double best = INFINITY;
    double time = 0.0;
    double base_sum = 0.0;
    double base_time = 0.0;
    int hits = 0;
    for (int s = 1; s <= seeds; ++s) {
      GtspOptions options;
      options.mode = mode;
      options.seed = static_cast<uint64_t>(s);
      options.num_threads = threads;
      const auto tour = taskseq::gtsp::SolveGtsp(problem->instance, options);
      if (!tour.ok()) return 1;
      sum += tour->cost;
      best = std::min(best, tour->cost);
      time += tour->stats.time_s;
      hits += tour->cost <= ref.best_known;
      // Baseline: one trial, no restarts, no destroy-and-repair beyond a token budget.
      GtspOptions base = options;
      base.mode = GtspMode::kFast;
      base.max_iterations = 1;
      base.num_threads = 1;
      const auto base_tour = taskseq::gtsp::SolveGtsp(problem->instance, base);
      base_sum += base_tour->cost;
      base_time += base_tour->stats.time_s;
    }
    const double mean = sum / seeds;
    const double gap = 100.0 * (mean / ref.best_known - 1.0);
    const double base_gap = 100.0 * (base_sum / seeds / ref.best_known - 1.0);
    gaps.push_back(gap);
    base_gaps.push_back(base_gap);
    within_half += gap <= 0.5;
    std::printf("%-11s %4d %9.0f | %11.1f %9.0f %7.3f %2d/%-2d %7.2f | %7.2f %7.1f | %7.3f %7.2f\n",
                name.c_str(), problem->instance.num_clusters(), ref.best_known, mean, best, gap,
                hits, seeds, time / seeds, base_gap, time / std::max(base_time, 1e-9),
                ref.glns_gap_pct, ref.glns_time_s);
    std::fflush(stdout);
  }
  double mean_gap = 0.0;
  for (double g : gaps) mean_gap += g;
  mean_gap /= std::max<size_t>(1, gaps.size());
  double mean_base = 0.0;
  for (double g : base_gaps) mean_base += g;
  mean_base /= std::max<size_t>(1, base_gaps.size());
  std::printf(
      "\noverall: mean gap %.4f %% (median %.4f %%), %d of %zu instances within 0.5 %%; "
      "baseline mean gap %.3f %%\n",
      mean_gap, Median(gaps), within_half, gaps.size(), mean_base);
  std::printf(
      "GLNS columns: stephenlsmith/glns-cpp docs/benchmark-2026-09-14.md (C++ port, "
      "Apple M4 Pro), via bench/data/glns_reference.tsv\n");
  std::printf(
      "GLKH (MAX_TRIALS 1000, one run, seed 1; measured on a machine like this one, as reported "
      "in issue 3): best known on 22 of 24 instances up to 1002 nodes, +0.37 %% on 157rat783, "
      "+0.08 %% on 200dsj1000, mean gap about 0.02 %%; 1.5-25 s up to 41 sets, 11-63 s at 40 "
      "sets, 5 min on 65rbg323, 1-2 min at 107-157 sets, 3.5-7.3 min at 200 sets\n");

  // Cancellation latency: cancel a thorough solve of the largest instance after 300 ms.
  if (!files.empty() && filter.empty() && max_sets >= files.back().first) {
    auto problem = taskseq::gtsp::ReadGtsplibFile(files.back().second);
    std::vector<double> latencies;
    for (int r = 0; r < 5; ++r) {
      const taskseq::common::Termination stop;
      GtspOptions options;
      options.mode = GtspMode::kThorough;
      std::thread canceller([stop] {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        stop.Cancel();
      });
      const auto t0 = std::chrono::steady_clock::now();
      const auto tour = taskseq::gtsp::SolveGtsp(problem->instance, options, stop);
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      canceller.join();
      latencies.push_back(1000 * (elapsed - 0.3));
    }
    std::printf(
        "cancellation latency on %s (5 runs, thorough mode, cancelled at 300 ms): "
        "median %.1f ms, max %.1f ms\n",
        problem->name.c_str(), Median(latencies),
        *std::max_element(latencies.begin(), latencies.end()));
  }
  return 0;
}
