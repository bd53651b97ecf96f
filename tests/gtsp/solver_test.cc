#include "core/gtsp/solver.h"

#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "core/common/random.h"
#include "core/gtsp/exact_solver.h"
#include "core/gtsp/symmetric_instance.h"

namespace taskseq::gtsp {
namespace {

// m clusters of min_size..max_size vertices with Euclidean costs; asymmetric instances stretch
// each direction of every edge by its own random factor in [1, 1.5), as real asymmetric
// instances (travel times, one-way costs) do.
GtspInstance RandomInstance(int m, int max_size, bool symmetric, uint64_t seed, int min_size = 1) {
  common::Rng rng(seed);
  std::vector<std::vector<int>> clusters(m);
  int n = 0;
  for (int c = 0; c < m; ++c) {
    const int size = min_size + static_cast<int>(rng.Below(max_size - min_size + 1));
    for (int k = 0; k < size; ++k) clusters[c].push_back(n++);
  }
  std::vector<double> xs(n);
  std::vector<double> ys(n);
  for (int v = 0; v < n; ++v) {
    xs[v] = rng.Uniform(0, 100);
    ys[v] = rng.Uniform(0, 100);
  }
  CostMatrix costs(static_cast<size_t>(n) * n);
  for (int u = 0; u < n; ++u) {
    for (int v = 0; v < n; ++v) {
      const double d = std::hypot(xs[u] - xs[v], ys[u] - ys[v]);
      costs[u * n + v] = std::round(symmetric ? d : d * rng.Uniform(1.0, 1.5));
    }
  }
  return *GtspInstance::FromMatrix(std::move(clusters), std::move(costs));
}

TEST(ExactSolverTest, SmallByHand) {
  // Two clusters {0}, {1, 2}: the best tour takes vertex 2 (0->2->0 costs 2 + 2).
  const auto inst = GtspInstance::FromMatrix({{0}, {1, 2}}, {0, 5, 2, 5, 0, 1, 2, 1, 0});
  ASSERT_TRUE(inst.ok());
  const auto tour = SolveGtspExact(*inst);
  ASSERT_TRUE(tour.ok());
  EXPECT_EQ(tour->cost, 4);
  EXPECT_TRUE(inst->ValidateTour(tour->vertices).ok());
}

// The heuristic's tour of `inst` from `seed` is a tour, costs what it says, and is optimal.
void ExpectOptimal(const GtspInstance& inst, uint64_t seed) {
  const auto exact = SolveGtspExact(inst);
  ASSERT_TRUE(exact.ok());
  GtspOptions options;
  options.seed = seed;
  const auto heuristic = SolveGtsp(inst, options);
  ASSERT_TRUE(heuristic.ok()) << heuristic.status();
  ASSERT_TRUE(inst.ValidateTour(heuristic->vertices).ok());
  EXPECT_DOUBLE_EQ(heuristic->cost, inst.TourCost(heuristic->vertices));
  EXPECT_DOUBLE_EQ(heuristic->cost, exact->cost) << "seed " << seed;
}

class HeuristicEqualsExact : public ::testing::TestWithParam<bool> {};

TEST_P(HeuristicEqualsExact, OnRandomSmallInstances) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    ExpectOptimal(RandomInstance(4 + static_cast<int>(seed % 9), 4, GetParam(), seed), seed);
  }
}

INSTANTIATE_TEST_SUITE_P(SymmetricAndAsymmetric, HeuristicEqualsExact, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "symmetric" : "asymmetric"; });

// Clusters of 10 to 16 vertices (a robot task's configurations) take the windowed vertex
// re-optimisation between repairs, which passes over the windows it has searched before:
// the search still reaches the optimum.
TEST(SolverTest, LargeClustersReachTheOptimum) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const GtspInstance inst = RandomInstance(9 + static_cast<int>(seed % 3), 16, true, seed, 10);
    ASSERT_GT(inst.num_vertices(), 8 * inst.num_clusters()) << "the windowed pass is not used";
    ExpectOptimal(inst, seed);
  }
}

// A ring of m clusters where only consecutive clusters are joined, plus decoy vertices
// with no edges at all: the only finite tours follow the ring through the real vertices.
TEST(SolverTest, NeverUsesAMissingEdgeWhenAFiniteTourExists) {
  const int m = 30;
  std::vector<std::vector<int>> clusters(m);
  std::vector<GtspEdge> edges;
  for (int c = 0; c < m; ++c) clusters[c] = {2 * c, 2 * c + 1};  // 2c real, 2c+1 decoy
  for (int c = 0; c < m; ++c) edges.push_back({2 * c, 2 * ((c + 1) % m), 1.0 + c % 3});
  const auto inst = GtspInstance::FromEdges(clusters, edges, /*symmetric=*/true);
  ASSERT_TRUE(inst.ok());
  EXPECT_EQ(inst->storage(), CostStorage::kSparse);
  const auto tour = SolveGtsp(*inst, {});
  ASSERT_TRUE(tour.ok()) << tour.status();
  EXPECT_TRUE(std::isfinite(tour->cost));
  for (int v : tour->vertices) EXPECT_EQ(v % 2, 0);
  // Sparse storage: far below a dense matrix of n^2 doubles.
  EXPECT_LT(tour->stats.memory_bytes, static_cast<size_t>(2 * m) * (2 * m) * sizeof(double));
}

TEST(SolverTest, SaysSoWhenNoFiniteTourExists) {
  // A path, not a cycle: 0 - 1 - 2 - 3 - 4 with no edge back.
  std::vector<GtspEdge> edges = {{0, 1, 1}, {1, 2, 1}, {2, 3, 1}, {3, 4, 1}};
  const auto inst = GtspInstance::FromEdges({{0}, {1}, {2}, {3}, {4}}, edges, true);
  ASSERT_TRUE(inst.ok());
  const auto tour = SolveGtsp(*inst, {});
  ASSERT_FALSE(tour.ok());
  EXPECT_EQ(tour.status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(SolveGtspExact(*inst).status().code(), absl::StatusCode::kNotFound);
}

TEST(SolverTest, SameSeedSameTourWhateverTheThreadCount) {
  const GtspInstance inst = RandomInstance(40, 5, true, 99);
  GtspOptions options;
  options.seed = 7;
  options.mode = GtspMode::kFast;
  options.num_threads = 1;
  const auto one = SolveGtsp(inst, options);
  options.num_threads = 2;
  const auto two = SolveGtsp(inst, options);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(one->vertices, two->vertices);
  EXPECT_EQ(one->cost, two->cost);
}

TEST(SolverTest, DefaultModeRunsSixteenTrialsAboveAHundredClusters) {
  for (const int clusters : {100, 101}) {
    const GtspInstance inst = RandomInstance(clusters, 3, true, 11);
    GtspOptions options;
    options.seed = 3;
    options.max_iterations = 16L * 50;  // short trials: their count is what is tested
    options.num_threads = 1;
    const auto one = SolveGtsp(inst, options);
    options.num_threads = 2;
    const auto two = SolveGtsp(inst, options);
    ASSERT_TRUE(one.ok() && two.ok());
    EXPECT_EQ(one->stats.trials, clusters > 100 ? 16 : 4) << clusters << " clusters";
    EXPECT_EQ(one->vertices, two->vertices) << clusters << " clusters";
  }
}

TEST(SolverTest, StartClusterAndWarmStart) {
  const GtspInstance inst = RandomInstance(25, 4, false, 5);
  GtspOptions options;
  options.start_cluster = 17;
  const auto tour = SolveGtsp(inst, options);
  ASSERT_TRUE(tour.ok());
  EXPECT_EQ(inst.cluster_of(tour->vertices[0]), 17);
  // Warm start from the answer with one cluster missing: the missing one is inserted.
  GtspOptions warm;
  warm.mode = GtspMode::kFast;
  warm.warm_start = tour->vertices;
  warm.warm_start.pop_back();
  warm.warm_start.push_back(-3);  // unknown vertex: dropped
  const auto again = SolveGtsp(inst, warm);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(inst.ValidateTour(again->vertices).ok());
  EXPECT_LE(again->cost, tour->cost * 1.02);
}

TEST(SolverTest, CancellationIsHonouredPromptly) {
  const GtspInstance inst = RandomInstance(150, 6, true, 3);
  const common::Termination stop;
  GtspOptions options;
  options.mode = GtspMode::kThorough;
  std::thread canceller([stop] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stop.Cancel();
  });
  const auto t0 = std::chrono::steady_clock::now();
  const auto tour = SolveGtsp(inst, options, stop);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  canceller.join();
  ASSERT_TRUE(tour.ok());
  EXPECT_EQ(tour->stats.stop_reason, common::StopReason::kCancelled);
  EXPECT_TRUE(inst.ValidateTour(tour->vertices).ok());
  // Generous on a shared machine; the latency itself is measured by the benchmark.
  EXPECT_LT(elapsed, 3.0);
}

// A robot instance's size: 3,000 configurations in 300 clusters, each joined to a few dozen
// others, a dense matrix of 72 MiB.
absl::StatusOr<ChargedInstance> RobotSizedInstance(common::MemoryBudget& memory) {
  constexpr int kClusters = 300;
  constexpr int kSize = 10;
  std::vector<std::vector<int>> clusters(kClusters);
  for (int v = 0; v < kClusters * kSize; ++v) clusters[v / kSize].push_back(v);
  common::Rng rng(5);
  std::vector<GtspEdge> edges;
  for (int u = 0; u < kClusters * kSize; ++u) {
    for (int k = 0; k < 40; ++k) {
      const int v = static_cast<int>(rng.Below(kClusters * kSize));
      if (v / kSize != u / kSize) edges.push_back({u, v, rng.Uniform(1, 10)});
    }
  }
  return BuildSymmetricInstance(clusters, kClusters * kSize, edges, memory);
}

// Building the instance and the search's view of it takes hundreds of ms at this size: both
// poll the stop, so a cancel there is not held up.
TEST(SolverTest, BuildingALargeInstanceAndItsSolverStopsWhenTold) {
  common::MemoryBudget memory(0.0);
  const common::Termination cancelled;
  cancelled.Cancel();
  std::vector<std::vector<int>> clusters = {{0}, {1}};
  EXPECT_EQ(BuildSymmetricInstance(clusters, 2, {{0, 1, 1.0}}, memory, cancelled).status().code(),
            absl::StatusCode::kCancelled);
  const common::Termination passed = common::Termination::After(0.0);
  EXPECT_EQ(BuildSymmetricInstance(clusters, 2, {{0, 1, 1.0}}, memory, passed).status().code(),
            absl::StatusCode::kDeadlineExceeded);

  const auto instance = [&memory] {
    auto built = RobotSizedInstance(memory);
    EXPECT_TRUE(built.ok()) << built.status();
    EXPECT_EQ(built->instance.storage(), CostStorage::kDense);
    return std::move(built->instance);
  };
  const auto whole_start = std::chrono::steady_clock::now();
  auto whole = GtspSolver::Create(instance(), common::Termination());
  const double whole_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - whole_start).count();
  ASSERT_TRUE(whole.ok()) << whole.status();
  EXPECT_EQ(GtspSolver::Create(instance(), cancelled).status().code(),
            absl::StatusCode::kCancelled);

  // Cancelled a few ms in, it returns long before a whole build would have ended.
  GtspInstance last = instance();
  const common::Termination stop;
  std::thread canceller([stop] {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    stop.Cancel();
  });
  const auto start = std::chrono::steady_clock::now();
  const auto stopped = GtspSolver::Create(std::move(last), stop);
  const double stopped_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  canceller.join();
  EXPECT_EQ(stopped.status().code(), absl::StatusCode::kCancelled);
  EXPECT_LT(stopped_s, whole_s) << "stopped after " << stopped_s << " s of a " << whole_s
                                << " s build";
}

TEST(SolverTest, ProgressReportsNonIncreasingBestCost) {
  const GtspInstance inst = RandomInstance(30, 4, true, 8);
  std::vector<double> bests;
  std::mutex mutex;
  GtspOptions options;
  options.num_threads = 1;
  const auto tour = SolveGtsp(inst, options, {}, [&](const common::ProgressEvent& e) {
    std::lock_guard lock(mutex);
    EXPECT_EQ(e.stage, "gtsp");
    EXPECT_LE(e.done, e.total);
    bests.push_back(e.best_cost);
  });
  ASSERT_TRUE(tour.ok());
  ASSERT_FALSE(bests.empty());
  for (size_t i = 1; i < bests.size(); ++i) EXPECT_LE(bests[i], bests[i - 1]);
  EXPECT_EQ(bests.back(), tour->cost);
}

TEST(SolverTest, RejectsBadOptionsAndInstances) {
  const GtspInstance inst = RandomInstance(5, 2, true, 1);
  GtspOptions options;
  options.start_cluster = 5;
  EXPECT_EQ(SolveGtsp(inst, options).status().code(), absl::StatusCode::kInvalidArgument);
  options = {};
  options.time_limit_s = -1;
  EXPECT_FALSE(SolveGtsp(inst, options).ok());
  options = {};
  options.cold_trials = kMaxColdTrials + 1;
  const absl::Status too_many = SolveGtsp(inst, options).status();
  EXPECT_EQ(too_many.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(too_many.message().find("cold_trials"), std::string_view::npos);
  options.cold_trials = kMaxColdTrials;
  options.max_iterations = kMaxColdTrials;  // one iteration per trial: the count is allowed
  EXPECT_TRUE(SolveGtsp(inst, options).ok());
  EXPECT_FALSE(GtspInstance::FromMatrix({{0}, {0}}, {0, 1, 1, 0}).ok());
  EXPECT_FALSE(GtspInstance::FromMatrix({{0}, {1}}, {0, NAN, 1, 0}).ok());
  EXPECT_FALSE(GtspInstance::FromMatrix({{0}, {}}, {0, 1, 1, 0}).ok());
  EXPECT_FALSE(GtspInstance::FromEdges({{0}, {1}}, {{0, 5, 1.0}}, true).ok());
}

TEST(SolverTest, CallbackCostsMatchTheMatrix) {
  const GtspInstance dense = RandomInstance(12, 3, false, 4);
  const auto callback = GtspInstance::FromCallback(
      [&] {
        std::vector<std::vector<int>> c;
        for (int i = 0; i < dense.num_clusters(); ++i) c.push_back(dense.cluster(i));
        return c;
      }(),
      dense.num_vertices(), [&](int u, int v) { return dense.Cost(u, v); });
  ASSERT_TRUE(callback.ok());
  const auto a = SolveGtspExact(dense);
  const auto b = SolveGtsp(*callback, {});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->cost, b->cost);
}

// The instance's clusters, as FromMatrix takes them.
std::vector<std::vector<int>> ClustersOf(const GtspInstance& inst) {
  std::vector<std::vector<int>> clusters;
  for (int c = 0; c < inst.num_clusters(); ++c) clusters.push_back(inst.cluster(c));
  return clusters;
}

// The instance's costs, as FromMatrix takes them.
CostMatrix MatrixOf(const GtspInstance& inst) {
  const int n = inst.num_vertices();
  CostMatrix costs(static_cast<size_t>(n) * n);
  for (int u = 0; u < n; ++u) {
    for (int v = 0; v < n; ++v) costs[static_cast<size_t>(u) * n + v] = inst.Cost(u, v);
  }
  return costs;
}

// Costs changed in place, in rounds as a lazy loop changes them (raised, blocked, lowered,
// the largest one raised and then lowered, which reprices the missing edges), solve as a
// new instance of the same costs does: the same tour for the same seed.
TEST(GtspSolverTest, CostsSetInPlaceSolveAsANewInstanceOfThemDoes) {
  GtspInstance start = RandomInstance(60, 6, true, 21);
  const int n = start.num_vertices();
  GtspSolver solver(std::move(start));
  common::Rng rng(5);
  // A short search, so that its path and not only its optimum shows what it read.
  GtspOptions options;
  options.mode = GtspMode::kFast;
  options.cold_trials = 1;
  options.max_iterations = 1000;
  options.seed = 3;
  for (int round = 0; round < 6; ++round) {
    std::vector<GtspEdge> edges;
    for (int k = 0; k < 200; ++k) {
      const int u = static_cast<int>(rng.Below(n));
      const int v = static_cast<int>(rng.Below(n));
      const double old = solver.instance().Cost(u, v);
      const double raised = std::isfinite(old) ? old * rng.Uniform(1.0, 3.0) : 50.0;
      // Lowered ones become their clusters' cheapest and their ends' nearest.
      edges.push_back({u, v, k % 5 == 0 ? kNoEdge : k % 3 == 0 ? raised * 0.02 : raised});
    }
    if (round == 2) edges.push_back({0, n - 1, 1e4});  // a new largest cost
    if (round == 4) edges.push_back({0, n - 1, 1.0});  // and it goes again
    ASSERT_TRUE(solver.SetSymmetricCosts(edges).ok());
    const auto fresh =
        GtspInstance::FromMatrix(ClustersOf(solver.instance()), MatrixOf(solver.instance()));
    ASSERT_TRUE(fresh.ok());
    ASSERT_TRUE(fresh->symmetric());
    EXPECT_EQ(solver.instance().max_finite_cost(), fresh->max_finite_cost()) << "round " << round;
    const auto mended = solver.Solve(options);
    const auto anew = SolveGtsp(*fresh, options);
    ASSERT_TRUE(mended.ok() && anew.ok()) << "round " << round;
    EXPECT_EQ(mended->vertices, anew->vertices) << "round " << round;
    EXPECT_EQ(mended->cost, anew->cost) << "round " << round;
  }
}

// Missing edges are priced above every finite cost: a cost set above that price reprices
// them, so a finite tour through it still beats one through a missing edge.
TEST(GtspSolverTest, ACostSetAboveTheMissingEdgesPriceRepricesThem) {
  CostMatrix costs(25, 1.0);
  for (int v = 0; v < 5; ++v) costs[v * 5 + v] = 0.0;
  GtspSolver solver(*GtspInstance::FromMatrix({{0}, {1}, {2}, {3}, {4}}, std::move(costs)));
  // Vertex 4 is left two edges, each dearer than a missing edge was priced before.
  ASSERT_TRUE(
      solver.SetSymmetricCosts({{4, 0, kNoEdge}, {4, 1, kNoEdge}, {4, 2, 1e7}, {4, 3, 1e7}}).ok());
  const auto tour = solver.Solve({});
  ASSERT_TRUE(tour.ok()) << tour.status();
  EXPECT_EQ(tour->cost, 2e7 + 3.0);
}

TEST(GtspSolverTest, CostsAreSetInPlaceOnlyInADenseSymmetricInstanceAndOnlyWhenAllAreGood) {
  GtspSolver solver(*GtspInstance::FromMatrix({{0}, {1}, {2}}, {0, 1, 2, 1, 0, 3, 2, 3, 0}));
  const absl::Status nan = solver.SetSymmetricCosts({{0, 1, 5.0}, {1, 2, NAN}});
  EXPECT_EQ(nan.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(nan.message().find("edges[1]"), std::string::npos) << nan;
  EXPECT_EQ(solver.SetSymmetricCosts({{0, 3, 1.0}}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(solver.SetSymmetricCosts({{2, 0, -1.0}}).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(solver.instance().Cost(0, 1), 1.0);  // nothing changed by a refused batch
  ASSERT_TRUE(solver.SetSymmetricCosts({{2, 1, 7.0}, {1, 1, 9.0}}).ok());
  EXPECT_EQ(solver.instance().Cost(1, 2), 7.0);
  EXPECT_EQ(solver.instance().Cost(1, 1), 0.0);
  EXPECT_EQ(solver.instance().max_finite_cost(), 7.0);

  auto sparse = GtspInstance::FromEdges({{0}, {1}}, {{0, 1, 1.0}}, true);
  ASSERT_TRUE(sparse.ok());
  EXPECT_EQ(sparse->SetSymmetricCosts({{0, 1, 2.0}}).code(), absl::StatusCode::kFailedPrecondition);
  auto asymmetric = GtspInstance::FromMatrix({{0}, {1}}, {0, 1, 2, 0});
  ASSERT_TRUE(asymmetric.ok());
  EXPECT_EQ(asymmetric->SetSymmetricCosts({{0, 1, 2.0}}).code(),
            absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace taskseq::gtsp
