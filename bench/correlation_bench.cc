// Task correlation: the k-d tree search against the O(n^2) definition, same tasks, same run.
// Run: build/bench/correlation_bench --benchmark_repetitions=5

#include <benchmark/benchmark.h>

#include "bench/ratio_table.h"
#include "core/common/random.h"
#include "core/sequencing/correlation.h"

namespace taskseq::sequencing {
namespace {

// n tasks on a 2 m x 1 m table, tool normal within 30 deg of straight down: a realistic
// cell, where translation dominates but orientation still matters.
std::vector<CorrelationTask> TableTasks(int n) {
  common::Rng rng(2024);
  std::vector<CorrelationTask> tasks;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d axis(rng.Normal(), rng.Normal(), 0.0);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(rng.Uniform(0, 0.5), axis.normalized()));
    tasks.push_back(
        {geometry::Pose(Eigen::Vector3d(rng.Uniform(0, 2), rng.Uniform(0, 1), 0.8), q.normalized()),
         false});
  }
  return tasks;
}

const CorrelationOptions kOptions{8, 0.05, 0.01};

void BM_Correlation_ours(benchmark::State& state) {
  const auto tasks = TableTasks(static_cast<int>(state.range(0)));
  size_t pairs = 0;
  for (auto _ : state) {
    auto c = CorrelateTasks(tasks, kOptions);
    pairs = c->num_pairs();
    benchmark::DoNotOptimize(c);
  }
  state.counters["pairs"] = static_cast<double>(pairs);
}

void BM_Correlation_baseline(benchmark::State& state) {
  const auto tasks = TableTasks(static_cast<int>(state.range(0)));
  size_t pairs = 0;
  for (auto _ : state) {
    auto c = CorrelateTasksBruteForce(tasks, kOptions);
    pairs = c->num_pairs();
    benchmark::DoNotOptimize(c);
  }
  state.counters["pairs"] = static_cast<double>(pairs);
}

// Registered as Correlation/ours/N and Correlation/baseline/N for the ratio table.
BENCHMARK(BM_Correlation_ours)
    ->Name("Correlation/ours")
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Correlation_baseline)
    ->Name("Correlation/baseline")
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace taskseq::sequencing

TASKSEQ_BENCHMARK_MAIN_WITH_RATIOS()
