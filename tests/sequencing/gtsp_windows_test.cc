#include "core/sequencing/gtsp_windows.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "core/common/random.h"
#include "core/gtsp/instance.h"

namespace taskseq::sequencing {
namespace {

// A geometric GTSP along a winding strip: cluster c is a spot on a serpentine path, its
// vertices scattered round it; every vertex pair of clusters within `reach` spots is an
// edge (Euclidean length). The clusters in path order are a good but not optimal tour.
struct Strip {
  std::vector<std::vector<int>> clusters;
  std::vector<double> x, y;
  std::vector<gtsp::GtspEdge> edges;

  double Length(int u, int v) const { return std::hypot(x[u] - x[v], y[u] - y[v]); }
};

// `reach` > 0: clusters up to `reach` spots along the strip are joined; `reach` = 0: those
// whose spots are at most 2.5 apart, so rows are joined across and a ball spans several.
Strip MakeStrip(int num_clusters, int per_cluster, int reach, uint64_t seed) {
  common::Rng rng(seed);
  Strip s;
  for (int c = 0; c < num_clusters; ++c) {
    const int row = c / 20;  // the strip runs back and forth in rows of 20
    const double cx = row % 2 == 0 ? c % 20 : 19 - c % 20;
    const double cy = 2.0 * row;
    std::vector<int>& cluster = s.clusters.emplace_back();
    for (int k = 0; k < per_cluster; ++k) {
      cluster.push_back(static_cast<int>(s.x.size()));
      s.x.push_back(cx + 1.5 * (rng.Uniform() - 0.5));
      s.y.push_back(cy + 1.5 * (rng.Uniform() - 0.5));
    }
  }
  const auto join = [&s](int a, int b) {
    for (int u : s.clusters[a]) {
      for (int v : s.clusters[b]) s.edges.push_back({u, v, s.Length(u, v)});
    }
  };
  for (int a = 0; a < num_clusters; ++a) {
    for (int d = 1; d <= reach; ++d) join(a, (a + d) % num_clusters);
    for (int b = a + 1; reach == 0 && b < num_clusters; ++b) {
      const int u = s.clusters[a].front();
      const int v = s.clusters[b].front();
      if (std::hypot(s.x[u] - s.x[v], s.y[u] - s.y[v]) <= 2.5 || b == a + 1) join(a, b);
    }
  }
  if (reach == 0) join(num_clusters - 1, 0);
  return s;
}

// The first vertex of every cluster, in path order.
std::vector<int> PathOrderTour(const Strip& s) {
  std::vector<int> tour;
  for (const std::vector<int>& cluster : s.clusters) tour.push_back(cluster.front());
  return tour;
}

double TourLength(const Strip& s, const std::vector<int>& tour) {
  double total = 0.0;
  for (size_t i = 0; i < tour.size(); ++i) total += s.Length(tour[i], tour[(i + 1) % tour.size()]);
  return total;
}

GtspWindowOptions SmallWindows() {
  GtspWindowOptions w;
  w.max_clusters = 20;
  w.max_vertices = 64;
  return w;
}

gtsp::GtspOptions FastOptions() {
  gtsp::GtspOptions o;
  o.mode = gtsp::GtspMode::kFast;
  o.seed = 3;
  return o;
}

absl::StatusOr<gtsp::GtspTour> Solve(const Strip& s, const std::vector<int>& tour,
                                     const gtsp::GtspOptions& o,
                                     const common::Termination& stop = common::Termination()) {
  common::MemoryBudget memory;
  return SolveGtspInWindows(s.clusters, static_cast<int>(s.x.size()), s.edges, tour, o,
                            SmallWindows(), memory, stop, {});
}

TEST(GtspWindowsTest, WindowsAreForManyClustersOfManyVertices) {
  const Strip s = MakeStrip(100, 4, 2, 1);
  EXPECT_TRUE(WantsWindows(s.clusters, 400, SmallWindows()));
  GtspWindowOptions wide = SmallWindows();
  wide.max_clusters = 60;  // two windows would hold them all
  EXPECT_FALSE(WantsWindows(s.clusters, 400, wide));
  wide = SmallWindows();
  wide.max_vertices = 200;  // one dense matrix would
  EXPECT_FALSE(WantsWindows(s.clusters, 400, wide));
}

TEST(GtspWindowsTest, TheTourVisitsEveryClusterOnceCostsItsEdgesAndIsShorter) {
  const Strip s = MakeStrip(200, 4, 3, 2);
  const std::vector<int> start = PathOrderTour(s);
  gtsp::GtspOptions o = FastOptions();
  o.start_cluster = 57;
  const auto tour = Solve(s, start, o);
  ASSERT_TRUE(tour.ok()) << tour.status();
  ASSERT_EQ(tour->vertices.size(), s.clusters.size());
  std::set<int> clusters;
  for (int v : tour->vertices) clusters.insert(v / 4);
  EXPECT_EQ(clusters.size(), s.clusters.size());
  EXPECT_EQ(tour->vertices.front() / 4, 57);
  EXPECT_NEAR(tour->cost, TourLength(s, tour->vertices), 1e-9 * tour->cost);
  EXPECT_LT(tour->cost, 0.9 * TourLength(s, start));
  EXPECT_GT(tour->stats.iterations, 0);
  EXPECT_EQ(tour->stats.stop_reason, common::StopReason::kNone);
}

TEST(GtspWindowsTest, AsGoodAsTheWholeSearchWithinTwoPercent) {
  const Strip s = MakeStrip(200, 4, 3, 3);
  const std::vector<int> start = PathOrderTour(s);
  const auto windows = Solve(s, start, FastOptions());
  ASSERT_TRUE(windows.ok()) << windows.status();
  auto instance = gtsp::GtspInstance::FromEdges(s.clusters, s.edges, /*symmetric=*/true);
  ASSERT_TRUE(instance.ok()) << instance.status();
  gtsp::GtspOptions o = FastOptions();
  o.warm_start = start;
  const auto whole = gtsp::SolveGtsp(*instance, o);
  ASSERT_TRUE(whole.ok()) << whole.status();
  EXPECT_LT(windows->cost, 1.02 * whole->cost) << "whole search " << whole->cost;
}

TEST(GtspWindowsTest, WindowsAcrossRowsHoldSeveralRunsOfTheTourAndStillGiveATour) {
  // Rows of 20 joined across: a ball takes parts of neighbouring rows, which the tour
  // visits far apart, so the fixed runs between them are several and may be re-ordered.
  const Strip s = MakeStrip(200, 3, 0, 8);
  const std::vector<int> start = PathOrderTour(s);
  ASSERT_TRUE(std::isfinite(TourLength(s, start)));
  const auto tour = Solve(s, start, FastOptions());
  ASSERT_TRUE(tour.ok()) << tour.status();
  std::set<int> clusters;
  for (int v : tour->vertices) clusters.insert(v / 3);
  EXPECT_EQ(clusters.size(), s.clusters.size());
  EXPECT_NEAR(tour->cost, TourLength(s, tour->vertices), 1e-9 * tour->cost);
  EXPECT_LT(tour->cost, 0.95 * TourLength(s, start));
}

// The vertices of clusters [first, last) in the order `tour` visits them from cluster 0's.
std::vector<int> VisitsOf(const std::vector<int>& tour, int per_cluster, int first, int last) {
  std::vector<int> from_zero = tour;
  std::rotate(
      from_zero.begin(),
      std::find_if(from_zero.begin(), from_zero.end(), [&](int v) { return v / per_cluster == 0; }),
      from_zero.end());
  std::vector<int> visits;
  for (int v : from_zero) {
    if (v / per_cluster >= first && v / per_cluster < last) visits.push_back(v);
  }
  return visits;
}

TEST(GtspWindowsTest, WindowsRoundTheGivenCentresMendThereAndLeaveTheRestAsItWas) {
  const Strip s = MakeStrip(200, 4, 2, 9);
  std::vector<int> start = PathOrderTour(s);
  std::swap(start[150], start[151]);  // one detour, far from cluster 0
  GtspWindowOptions focused = SmallWindows();
  focused.max_sweeps = 1;
  focused.centres = {150, 151, 149};  // the second and third lie in the first's window
  common::MemoryBudget memory;
  const auto mended =
      SolveGtspInWindows(s.clusters, 800, s.edges, start, FastOptions(), focused, memory, {}, {});
  ASSERT_TRUE(mended.ok()) << mended.status();
  EXPECT_LT(mended->cost, TourLength(s, start) - 1e-6);
  EXPECT_NEAR(mended->cost, TourLength(s, mended->vertices), 1e-9 * mended->cost);
  EXPECT_EQ(VisitsOf(mended->vertices, 4, 0, 120), VisitsOf(start, 4, 0, 120));
  GtspWindowOptions swept = SmallWindows();
  swept.max_sweeps = 1;
  const auto whole =
      SolveGtspInWindows(s.clusters, 800, s.edges, start, FastOptions(), swept, memory, {}, {});
  ASSERT_TRUE(whole.ok()) << whole.status();
  EXPECT_LT(3 * mended->stats.iterations, whole->stats.iterations);  // one window of 20
  focused.centres = {200};
  EXPECT_EQ(
      SolveGtspInWindows(s.clusters, 800, s.edges, start, FastOptions(), focused, memory, {}, {})
          .status()
          .code(),
      absl::StatusCode::kInvalidArgument);
}

TEST(GtspWindowsTest, SameSeedSameTourWhateverTheThreads) {
  const Strip s = MakeStrip(120, 4, 2, 4);
  gtsp::GtspOptions o = FastOptions();
  o.num_threads = 1;
  const auto one = Solve(s, PathOrderTour(s), o);
  o.num_threads = 2;
  const auto two = Solve(s, PathOrderTour(s), o);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(one->vertices, two->vertices);
  EXPECT_EQ(one->cost, two->cost);
}

TEST(GtspWindowsTest, ACancelledSearchReturnsAValidTourAtOnce) {
  const Strip s = MakeStrip(120, 4, 2, 5);
  const common::Termination stop;
  stop.Cancel();
  const auto tour = Solve(s, PathOrderTour(s), FastOptions(), stop);
  ASSERT_TRUE(tour.ok()) << tour.status();
  EXPECT_EQ(tour->stats.stop_reason, common::StopReason::kCancelled);
  EXPECT_EQ(tour->vertices, PathOrderTour(s));
  EXPECT_EQ(tour->stats.iterations, 0);
}

TEST(GtspWindowsTest, ALegThatIsNoEdgeIsRoutedAroundOrReported) {
  Strip s = MakeStrip(120, 4, 2, 6);
  // Swapping clusters three spots apart leaves two legs four spots long: no edges.
  std::vector<int> start = PathOrderTour(s);
  std::swap(start[30], start[33]);
  ASSERT_FALSE(std::isfinite(TourLength(s, start)) &&
               std::any_of(s.edges.begin(), s.edges.end(), [&](const gtsp::GtspEdge& e) {
                 return e.from == start[29] && e.to == start[30];
               }));
  const auto repaired = Solve(s, start, FastOptions());
  ASSERT_TRUE(repaired.ok()) << repaired.status();
  EXPECT_TRUE(std::isfinite(repaired->cost));
  // Cluster 40 joined to nothing: no tour of finite cost exists.
  s.edges.erase(
      std::remove_if(s.edges.begin(), s.edges.end(),
                     [](const gtsp::GtspEdge& e) { return e.from / 4 == 40 || e.to / 4 == 40; }),
      s.edges.end());
  const auto none = Solve(s, PathOrderTour(s), FastOptions());
  EXPECT_EQ(none.status().code(), absl::StatusCode::kNotFound) << none.status();
}

TEST(GtspWindowsTest, BadToursAndOptionsAreRefusedAndMemoryIsCharged) {
  const Strip s = MakeStrip(100, 4, 2, 7);
  std::vector<int> repeated = PathOrderTour(s);
  repeated[5] = repeated[4] + 1;  // cluster 1's vertex twice
  EXPECT_EQ(Solve(s, repeated, FastOptions()).status().code(), absl::StatusCode::kInvalidArgument);
  std::vector<int> short_tour = PathOrderTour(s);
  short_tour.pop_back();
  EXPECT_EQ(Solve(s, short_tour, FastOptions()).status().code(),
            absl::StatusCode::kInvalidArgument);
  common::MemoryBudget memory;
  GtspWindowOptions bad = SmallWindows();
  bad.max_sweeps = 0;
  EXPECT_EQ(SolveGtspInWindows(s.clusters, 400, s.edges, PathOrderTour(s), FastOptions(), bad,
                               memory, {}, {})
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  common::MemoryBudget tiny(64 * 1024);
  const auto refused = SolveGtspInWindows(s.clusters, 400, s.edges, PathOrderTour(s), FastOptions(),
                                          SmallWindows(), tiny, {}, {});
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(refused.status().message().find("GTSP"), std::string::npos) << refused.status();
  EXPECT_EQ(tiny.used_bytes(), 0.0);
}

}  // namespace
}  // namespace taskseq::sequencing
