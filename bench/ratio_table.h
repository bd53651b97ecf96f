#pragma once

/// @file
/// A Google Benchmark reporter that also prints, after the usual output, a table of
/// ours-versus-baseline ratios: for each benchmark "Name/ours/ARG" with a twin
/// "Name/baseline/ARG", the median real time of each and baseline / ours.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace taskseq::bench {

/// Console reporter that collects per-run real times and prints the ratio table at the end.
class RatioTableReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration) continue;
      times_[run.run_name.str()].push_back(run.GetAdjustedRealTime());
    }
    ConsoleReporter::ReportRuns(runs);
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n%-40s %14s %14s %10s\n", "benchmark (median of repetitions)", "ours", "baseline",
                "speedup");
    for (const auto& [name, ours] : times_) {
      const size_t pos = name.find("/ours");
      if (pos == std::string::npos) continue;
      std::string twin = name;
      twin.replace(pos, 5, "/baseline");
      const auto it = times_.find(twin);
      if (it == times_.end()) continue;
      const double a = Median(ours);
      const double b = Median(it->second);
      std::string label = name;
      label.erase(pos, 5);
      std::printf("%-40s %14.4g %14.4g %9.1fx\n", label.c_str(), a, b, b / a);
    }
    std::printf("(times in the benchmark's unit; speedup = baseline / ours)\n");
  }

 private:
  static double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }
  std::map<std::string, std::vector<double>> times_;
};

}  // namespace taskseq::bench

/// Runs the registered benchmarks with the ratio table after them.
#define TASKSEQ_BENCHMARK_MAIN_WITH_RATIOS()                          \
  int main(int argc, char** argv) {                                   \
    benchmark::Initialize(&argc, argv);                               \
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1; \
    taskseq::bench::RatioTableReporter reporter;                      \
    benchmark::RunSpecifiedBenchmarks(&reporter);                     \
    benchmark::Shutdown();                                            \
    return 0;                                                         \
  }
