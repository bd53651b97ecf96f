// The task-space tour: our sparse point tour against the GTSP solver on singleton clusters
// and a dense distance matrix (what the task-space tour used before), on the same points in
// the same run. The "length" counters compare the tours; the ratio table compares times.
// Run: build/bench/point_tour_bench --benchmark_repetitions=3

#include <benchmark/benchmark.h>

#include "bench/ratio_table.h"
#include "core/common/random.h"
#include "core/geometry/point_tour.h"
#include "core/gtsp/instance.h"
#include "core/gtsp/solver.h"

namespace taskseq::geometry {
namespace {

// n task positions over a 1.2 m x 0.8 m table, 0 to 0.3 m above it.
std::vector<Eigen::Vector3d> TablePoints(int n) {
  common::Rng rng(2026);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    points.emplace_back(rng.Uniform(0.2, 1.4), rng.Uniform(-0.4, 0.4), rng.Uniform(0.0, 0.3));
  }
  return points;
}

void BM_TaskSpaceTour_ours(benchmark::State& state) {
  const auto points = TablePoints(static_cast<int>(state.range(0)));
  double length = 0.0;
  for (auto _ : state) {
    const auto order = SolvePointTour(points, 0, {}, {});
    length = ClosedTourLength(points, *order);
  }
  state.counters["length"] = length;
}

void BM_TaskSpaceTour_baseline(benchmark::State& state) {
  const auto points = TablePoints(static_cast<int>(state.range(0)));
  const auto m = static_cast<int>(points.size());
  double length = 0.0;
  for (auto _ : state) {
    std::vector<std::vector<int>> singletons(m);
    gtsp::CostMatrix d(static_cast<size_t>(m) * m);
    for (int i = 0; i < m; ++i) {
      singletons[i] = {i};
      for (int j = 0; j < m; ++j)
        d[static_cast<size_t>(i) * m + j] = (points[i] - points[j]).norm();
    }
    const auto instance = gtsp::GtspInstance::FromMatrix(std::move(singletons), std::move(d));
    gtsp::GtspOptions options;
    options.start_cluster = 0;
    const auto tour = gtsp::SolveGtsp(*instance, options);
    length = ClosedTourLength(points, tour->vertices);
  }
  state.counters["length"] = length;
}

// The baseline stops at 300 points: beyond, its solve runs into the 30 s safety stop.
BENCHMARK(BM_TaskSpaceTour_ours)
    ->Name("TaskSpaceTour/ours")
    ->Arg(100)
    ->Arg(300)
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TaskSpaceTour_baseline)
    ->Name("TaskSpaceTour/baseline")
    ->Arg(100)
    ->Arg(300)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace taskseq::geometry

TASKSEQ_BENCHMARK_MAIN_WITH_RATIOS()
