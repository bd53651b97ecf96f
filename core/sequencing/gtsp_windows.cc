#include "core/sequencing/gtsp_windows.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/random.h"
#include "core/common/status_macros.h"

namespace taskseq::sequencing {

namespace {

using gtsp::GtspEdge;
using gtsp::kNoEdge;

}  // namespace

// Every edge both ways, by vertex, so that a window finds its edges from its vertices
// (costs stay in the edge list); the clusters each cluster shares an edge with; the
// cluster of each vertex.
struct WindowGraph::Parts {
  std::vector<size_t> start;  // num_vertices + 1 offsets into `to` and `edge`
  std::vector<int> to;
  std::vector<uint32_t> edge;          // index into the edge list
  std::vector<std::vector<int>> near;  // per cluster, ascending
  std::vector<int> cluster_of;
  std::vector<std::vector<int>> clusters;
  size_t num_edges = 0;
};

namespace {

// The parts' adjacency read with one edge list's costs.
struct Adjacency {
  const WindowGraph::Parts& parts;
  const std::vector<GtspEdge>& edges;

  size_t begin(int u) const { return parts.start[u]; }
  size_t end(int u) const { return parts.start[u + 1]; }
  int to(size_t k) const { return parts.to[k]; }
  double cost(size_t k) const { return edges[parts.edge[k]].cost; }
  double Cost(int u, int v) const {
    for (size_t k = begin(u); k < end(u); ++k) {
      if (to(k) == v) return cost(k);
    }
    return kNoEdge;
  }
};

void BuildAdjacency(int num_vertices, const std::vector<GtspEdge>& edges, WindowGraph::Parts& a) {
  a.start.assign(static_cast<size_t>(num_vertices) + 1, 0);
  for (const GtspEdge& e : edges) {
    ++a.start[e.from + 1];
    ++a.start[e.to + 1];
  }
  std::partial_sum(a.start.begin(), a.start.end(), a.start.begin());
  a.to.resize(a.start.back());
  a.edge.resize(a.start.back());
  std::vector<size_t> next(a.start.begin(), a.start.end() - 1);
  for (size_t i = 0; i < edges.size(); ++i) {
    const GtspEdge& e = edges[i];
    a.to[next[e.from]] = e.to;
    a.edge[next[e.from]++] = static_cast<uint32_t>(i);
    a.to[next[e.to]] = e.from;
    a.edge[next[e.to]++] = static_cast<uint32_t>(i);
  }
}

// The clusters joined by at least one edge, per cluster, ascending: the correlation's
// neighbourhood, so a ball in it is a compact region of the task space.
void BuildClusterGraph(WindowGraph::Parts& parts) {
  parts.near.assign(parts.clusters.size(), {});
  for (size_t c = 0; c < parts.clusters.size(); ++c) {
    std::vector<int>& near = parts.near[c];
    for (int u : parts.clusters[c]) {
      for (size_t k = parts.start[u]; k < parts.start[u + 1]; ++k) {
        near.push_back(parts.cluster_of[parts.to[k]]);
      }
      std::sort(near.begin(), near.end());
      near.erase(std::unique(near.begin(), near.end()), near.end());
    }
    near.shrink_to_fit();
  }
}

// The clusters of one window: a breadth-first ball round `centre` in the cluster graph, as
// many as the options allow. `hub` (the home cluster, joined to all) may be in it but is
// not expanded, or every ball would take clusters by index.
std::vector<int> BallOf(const std::vector<std::vector<int>>& graph,
                        const std::vector<std::vector<int>>& clusters, int centre, int hub,
                        int max_clusters, int max_vertices, std::vector<char>& taken) {
  std::vector<int> ball = {centre};
  taken[centre] = 1;
  size_t vertices = clusters[centre].size();
  for (size_t next = 0; next < ball.size() && static_cast<int>(ball.size()) < max_clusters;
       ++next) {
    if (ball[next] == hub) continue;
    for (int c : graph[ball[next]]) {
      if (taken[c]) continue;
      if (static_cast<int>(ball.size()) >= max_clusters ||
          vertices + clusters[c].size() + ball.size() > static_cast<size_t>(max_vertices)) {
        break;
      }
      taken[c] = 1;
      vertices += clusters[c].size();
      ball.push_back(c);
    }
  }
  for (int c : ball) taken[c] = 0;
  return ball;
}

// A window as a small asymmetric instance. The tour alternates runs of window clusters
// and runs outside; each outside run is fixed and stands as one vertex (local 0 .. k-1):
// entering it is entering the run's first vertex, leaving it is leaving its last. Any tour
// of the small instance, read with the runs put back, is a tour of the whole, and costs
// the same as it up to the fixed runs' inside legs.
struct WindowInstance {
  std::vector<std::vector<int>> runs;  // outside runs, tour vertices in order
  std::vector<int> global;             // local vertex -> tour vertex (-1 for a run)
  std::vector<std::vector<int>> clusters;
  gtsp::CostMatrix matrix;
  std::vector<int> warm;
};

WindowInstance BuildWindow(const Adjacency& adjacency, const std::vector<int>& tour,
                           const std::vector<char>& in_window, std::vector<int>& local) {
  const std::vector<std::vector<int>>& clusters = adjacency.parts.clusters;
  const std::vector<int>& cluster_of = adjacency.parts.cluster_of;
  const int m = static_cast<int>(tour.size());
  const auto inside = [&](int i) { return in_window[cluster_of[tour[(i % m + m) % m]]] != 0; };
  int first = 0;  // a window vertex right after an outside one
  while (!(inside(first) && !inside(first - 1))) ++first;
  WindowInstance out;
  std::vector<int> window_tour;  // the warm tour, runs as -(run + 1)
  for (int j = 0; j < m; ++j) {
    const int v = tour[(first + j) % m];
    if (inside(first + j)) {
      window_tour.push_back(v);
    } else {
      if (inside(first + j - 1)) {
        window_tour.push_back(-static_cast<int>(out.runs.size()) - 1);
        out.runs.emplace_back();
      }
      out.runs.back().push_back(v);
    }
  }
  const int k = static_cast<int>(out.runs.size());
  for (int r = 0; r < k; ++r) {
    out.global.push_back(-1);
    out.clusters.push_back({r});
  }
  for (int v_tour : window_tour) {
    if (v_tour < 0) {
      out.warm.push_back(-v_tour - 1);
      continue;
    }
    std::vector<int>& cluster = out.clusters.emplace_back();
    for (int v : clusters[cluster_of[v_tour]]) {
      local[v] = static_cast<int>(out.global.size());
      if (v == v_tour) out.warm.push_back(local[v]);
      cluster.push_back(local[v]);
      out.global.push_back(v);
    }
  }
  const size_t n = out.global.size();
  out.matrix.assign(n * n, kNoEdge);
  for (size_t u = 0; u < n; ++u) out.matrix[u * n + u] = 0.0;
  // Run ends: entering run r is entering runs[r].front(), leaving it is leaving .back().
  std::vector<std::pair<int, int>> ends;  // (tour vertex, run), sorted
  for (int r = 0; r < k; ++r) {
    ends.emplace_back(out.runs[r].front(), r);
    if (out.runs[r].size() > 1) ends.emplace_back(out.runs[r].back(), r);
  }
  std::sort(ends.begin(), ends.end());
  const auto run_of = [&](int v) {
    const auto it = std::lower_bound(ends.begin(), ends.end(), std::make_pair(v, -1));
    return it != ends.end() && it->first == v ? it->second : -1;
  };
  for (size_t lu = k; lu < n; ++lu) {
    const int u = out.global[lu];
    for (size_t e = adjacency.begin(u); e < adjacency.end(u); ++e) {
      const int v = adjacency.to(e);
      const double cost = adjacency.cost(e);
      if (local[v] >= k) {
        out.matrix[lu * n + local[v]] = cost;
        continue;
      }
      const int r = run_of(v);
      if (r < 0) continue;
      if (v == out.runs[r].front()) out.matrix[lu * n + r] = cost;  // lu -> run r
      if (v == out.runs[r].back()) out.matrix[r * n + lu] = cost;   // run r -> lu
    }
  }
  for (int a = 0; a < k; ++a) {
    for (int b = 0; b < k; ++b) {
      if (a != b) out.matrix[a * n + b] = adjacency.Cost(out.runs[a].back(), out.runs[b].front());
    }
  }
  for (size_t lu = k; lu < n; ++lu) local[out.global[lu]] = -1;
  return out;
}

// The whole tour a window's tour stands for: each run's vertex replaced by the run.
std::vector<int> WholeTour(const WindowInstance& window, const std::vector<int>& path) {
  std::vector<int> tour;
  for (int lv : path) {
    if (window.global[lv] >= 0) {
      tour.push_back(window.global[lv]);
    } else {
      tour.insert(tour.end(), window.runs[lv].begin(), window.runs[lv].end());
    }
  }
  return tour;
}

double TourCostOf(const Adjacency& adjacency, const std::vector<int>& tour) {
  double total = 0.0;
  for (size_t i = 0; i < tour.size(); ++i) {
    total += adjacency.Cost(tour[i], tour[(i + 1) % tour.size()]);
  }
  return total;
}

absl::Status ValidateTour(const std::vector<std::vector<int>>& clusters,
                          const std::vector<int>& cluster_of, const std::vector<int>& tour) {
  std::vector<char> seen(clusters.size(), 0);
  for (int v : tour) {
    if (v < 0 || v >= static_cast<int>(cluster_of.size()) || cluster_of[v] < 0 ||
        seen[cluster_of[v]]) {
      return absl::InvalidArgumentError(
          "gtsp windows: the tour repeats a cluster or a vertex "
          "is out of range");
    }
    seen[cluster_of[v]] = 1;
  }
  if (tour.size() != clusters.size() || tour.size() < 4) {
    return absl::InvalidArgumentError(absl::StrCat("gtsp windows: the tour has ", tour.size(),
                                                   " of ", clusters.size(),
                                                   " clusters (at least 4 needed)"));
  }
  return absl::OkStatus();
}

}  // namespace

bool WantsWindows(const std::vector<std::vector<int>>& clusters, int num_vertices,
                  const GtspWindowOptions& windows) {
  return static_cast<long>(clusters.size()) >= 2L * windows.max_clusters &&
         num_vertices > 2L * windows.max_vertices;
}

WindowGraph::WindowGraph() = default;
WindowGraph::WindowGraph(WindowGraph&&) noexcept = default;
WindowGraph& WindowGraph::operator=(WindowGraph&&) noexcept = default;
WindowGraph::~WindowGraph() = default;

size_t WindowGraph::num_edges() const { return parts_ == nullptr ? 0 : parts_->num_edges; }

absl::StatusOr<WindowGraph> WindowGraph::Build(const std::vector<std::vector<int>>& clusters,
                                               int num_vertices, const std::vector<GtspEdge>& edges,
                                               common::MemoryBudget& memory) {
  auto parts = std::make_unique<Parts>();
  parts->cluster_of.assign(std::max(0, num_vertices), -1);
  for (size_t c = 0; c < clusters.size(); ++c) {
    for (int v : clusters[c]) {
      if (v < 0 || v >= num_vertices || parts->cluster_of[v] >= 0) {
        return absl::InvalidArgumentError(absl::StrCat("gtsp windows: vertex ", v, " of cluster ",
                                                       c, " is out of range or in two clusters"));
      }
      parts->cluster_of[v] = static_cast<int>(c);
    }
  }
  if (edges.size() > std::numeric_limits<uint32_t>::max()) {
    return absl::InvalidArgumentError(
        absl::StrCat("gtsp windows: ", edges.size(), " edges (at most 2^32 - 1)"));
  }
  for (const GtspEdge& e : edges) {
    if (e.from < 0 || e.to < 0 || e.from >= num_vertices || e.to >= num_vertices) {
      return absl::InvalidArgumentError(
          absl::StrCat("gtsp windows: edge ", e.from, " -> ", e.to, " is out of range"));
    }
  }
  WindowGraph graph;
  // Both directions of every edge, the offsets (and their copy while filling), each
  // vertex's cluster, and about as much again for the cluster graph's neighbour lists.
  TASKSEQ_ASSIGN_OR_RETURN(
      graph.charge_,
      common::ScopedCharge::Make(
          memory,
          static_cast<double>(edges.size()) * 2 * (sizeof(int) + sizeof(uint32_t)) +
              static_cast<double>(num_vertices) * (2 * sizeof(size_t) + 2 * sizeof(int)),
          absl::StrCat("the GTSP edges' adjacency (", edges.size(), " edges)")));
  parts->clusters = clusters;
  parts->num_edges = edges.size();
  BuildAdjacency(num_vertices, edges, *parts);
  BuildClusterGraph(*parts);
  graph.parts_ = std::move(parts);
  return graph;
}

absl::StatusOr<gtsp::GtspTour> SolveGtspInWindows(
    const std::vector<std::vector<int>>& clusters, int num_vertices,
    const std::vector<GtspEdge>& edges, const std::vector<int>& tour,
    const gtsp::GtspOptions& options, const GtspWindowOptions& windows,
    common::MemoryBudget& memory, const common::Termination& stop,
    const common::ProgressSink& progress) {
  TASKSEQ_ASSIGN_OR_RETURN(const WindowGraph graph,
                           WindowGraph::Build(clusters, num_vertices, edges, memory));
  return SolveGtspInWindows(graph, edges, tour, options, windows, memory, stop, progress);
}

absl::StatusOr<gtsp::GtspTour> SolveGtspInWindows(
    const WindowGraph& graph, const std::vector<GtspEdge>& edges, const std::vector<int>& tour,
    const gtsp::GtspOptions& options, const GtspWindowOptions& windows,
    common::MemoryBudget& memory, const common::Termination& stop,
    const common::ProgressSink& progress) {
  const auto started = std::chrono::steady_clock::now();
  if (windows.max_clusters < 2 || windows.max_vertices < 3 || windows.max_sweeps < 1 ||
      windows.iterations_per_cluster < 0) {
    return absl::InvalidArgumentError(
        "gtsp windows: max_clusters >= 2, max_vertices >= 3, max_sweeps >= 1 and "
        "iterations_per_cluster >= 0 needed");
  }
  if (graph.parts_ == nullptr || edges.size() != graph.num_edges()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "gtsp windows: ", edges.size(), " edges for a graph built on ", graph.num_edges()));
  }
  const WindowGraph::Parts& parts = *graph.parts_;
  const std::vector<std::vector<int>>& clusters = parts.clusters;
  const std::vector<int>& cluster_of = parts.cluster_of;
  TASKSEQ_RETURN_IF_ERROR(ValidateTour(clusters, cluster_of, tour));
  for (int c : windows.centres) {
    if (c < 0 || c >= static_cast<int>(clusters.size())) {
      return absl::InvalidArgumentError(
          absl::StrCat("gtsp windows: centre ", c, " is not a cluster"));
    }
  }
  for (const GtspEdge& e : edges) {
    if (std::isnan(e.cost) || e.cost < 0.0) {
      return absl::InvalidArgumentError(absl::StrCat("gtsp windows: edge ", e.from, " -> ", e.to,
                                                     " costs ", e.cost, ", must be >= 0 or +inf"));
    }
  }
  const Adjacency adjacency{parts, edges};
  std::vector<int> local(cluster_of.size(), -1);  // tour vertex -> window vertex, while building

  const int m = static_cast<int>(tour.size());
  std::vector<char> in_window(clusters.size(), 0);
  std::vector<char> covered(clusters.size(), 0);  // in a window of this sweep
  std::vector<int> current = tour;
  double current_cost = TourCostOf(adjacency, current);

  gtsp::GtspTour out;
  const int stride = std::max(1, windows.max_clusters / 2);
  for (int sweep = 0; sweep < windows.max_sweeps; ++sweep) {
    bool improved = false;
    std::fill(covered.begin(), covered.end(), 0);
    // Windows centred on the given clusters, or on every stride-th cluster of the tour,
    // shifted each sweep.
    const bool focused = !windows.centres.empty();
    const int windows_per_sweep =
        focused ? static_cast<int>(windows.centres.size()) : (m + stride - 1) / stride;
    for (int w = 0; w < windows_per_sweep && out.stats.stop_reason == common::StopReason::kNone;
         ++w) {
      out.stats.stop_reason = stop.Check();
      if (out.stats.stop_reason != common::StopReason::kNone) break;

      const int centre =
          focused ? windows.centres[w] : cluster_of[current[(w * stride + sweep * stride / 2) % m]];
      if (focused && covered[centre]) continue;
      const std::vector<int> ball =
          BallOf(parts.near, clusters, centre, options.start_cluster,
                 std::min(windows.max_clusters, m - 2), windows.max_vertices, in_window);
      for (int c : ball) covered[c] = 1;
      if (ball.size() < 2) continue;
      for (int c : ball) in_window[c] = 1;
      WindowInstance window = BuildWindow(adjacency, current, in_window, local);
      for (int c : ball) in_window[c] = 0;
      const double n = static_cast<double>(window.global.size());
      TASKSEQ_ASSIGN_OR_RETURN(
          const common::ScopedCharge window_charge,
          // The matrix and the solver's copy of it.
          common::ScopedCharge::Make(
              memory, 2.0 * n * n * sizeof(double),
              absl::StrCat("a GTSP window (", window.global.size(), " configurations)")));
      TASKSEQ_ASSIGN_OR_RETURN(
          const gtsp::GtspInstance instance,
          gtsp::GtspInstance::FromMatrix(std::move(window.clusters), std::move(window.matrix)));
      gtsp::GtspOptions o = options;
      o.seed = common::DeriveSeed(options.seed, static_cast<uint64_t>(sweep) * 1000003u + w);
      o.start_cluster = 0;
      o.warm_start = window.warm;
      if (windows.iterations_per_cluster > 0) {
        o.max_iterations =
            static_cast<long>(windows.iterations_per_cluster) * static_cast<long>(ball.size());
      }
      absl::StatusOr<gtsp::GtspTour> result = gtsp::SolveGtsp(instance, o, stop);
      // A window with no tour of finite cost stays as it is: another may mend it.
      if (absl::IsNotFound(result.status())) continue;
      TASKSEQ_ASSIGN_OR_RETURN(const gtsp::GtspTour solved, std::move(result));
      out.stats.iterations += solved.stats.iterations;
      out.stats.trials += solved.stats.trials;
      out.stats.memory_bytes = std::max(out.stats.memory_bytes, solved.stats.memory_bytes);
      if (solved.stats.stop_reason != common::StopReason::kNone) {
        out.stats.stop_reason = solved.stats.stop_reason;
      }

      const double before = instance.TourCost(window.warm);
      const bool cheaper =
          solved.cost < before &&
          !(std::isfinite(before) && before - solved.cost <= 1e-9 * std::max(1.0, before));
      if (cheaper) {
        improved = true;
        current = WholeTour(window, solved.vertices);
        // The window's tour leaves out only the fixed runs' inner legs: the whole changes
        // by as much as it.
        current_cost = std::isfinite(current_cost) && std::isfinite(before)
                           ? current_cost + (solved.cost - before)
                           : TourCostOf(adjacency, current);
      }
      common::Report(progress,
                     {"gtsp", static_cast<double>(w + 1), static_cast<double>(windows_per_sweep),
                      current_cost, absl::StrCat("window sweep ", sweep + 1)});
    }
    if (!improved || out.stats.stop_reason != common::StopReason::kNone) break;
  }

  out.cost = current_cost;
  if (!std::isfinite(out.cost)) {
    return absl::NotFoundError("gtsp: no tour of finite cost: every window's tour misses an edge");
  }
  if (options.start_cluster >= 0) {
    const auto home = std::find_if(current.begin(), current.end(),
                                   [&](int v) { return cluster_of[v] == options.start_cluster; });
    std::rotate(current.begin(), home, current.end());
  }
  out.vertices = std::move(current);
  out.stats.time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  out.stats.time_to_best_s = out.stats.time_s;
  return out;
}

}  // namespace taskseq::sequencing
