#include "core/roadmap/edge_costs.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <memory>
#include <mutex>
#include <queue>

#include "absl/strings/str_cat.h"
#include "core/common/parallel_for.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"

namespace taskseq::roadmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The most targets a search from one source bounds its keys by (A*); above, Dijkstra.
constexpr size_t kMaxBoundedTargets = 16;

// A configuration's connections to the roadmap, with lazily cached verdicts.
struct Attachment {
  std::vector<std::pair<int, double>> nodes;  // (roadmap node, distance)
  std::unique_ptr<std::atomic<uint8_t>[]> state;
};

bool AttachValid(const Attachment& at, size_t k, const Eigen::VectorXd& q, const Roadmap& roadmap,
                 const collision::MotionChecker& motion) {
  const uint8_t s = at.state[k].load(std::memory_order_relaxed);
  if (s != 0) return s == 1;
  // The roadmap node is free by construction and q is checked by the caller.
  const bool valid = motion.IsInteriorFree(q, roadmap.node(at.nodes[k].first));
  at.state[k].store(valid ? 1 : 2, std::memory_order_relaxed);
  return valid;
}

// One Dijkstra's scratch space, reused across the sources a thread handles.
struct Scratch {
  std::vector<double> dist;
  std::vector<int> parent;  // roadmap node, or -1 - k for the source's attachment k
  std::vector<int> epoch;   // epoch[node] == current: node closed in this search
  int current = 0;
  // Target links per roadmap node for this search: head[node] -> first link.
  std::vector<int> head;
  std::vector<int> head_epoch;
  struct Link {
    int target_slot;
    int attach_index;
    double length;
    int next;
  };
  std::vector<Link> links;
};

struct HeapEntry {
  double key;   // cost + the distance bound to the nearest target (A*)
  double cost;  // path length from the source
  int node;     // roadmap node, or num_nodes + target slot
  int parent;   // roadmap node, or -1 - k for the source's attachment k
  int via;      // neighbour-list entry of the roadmap edge, or -1
  bool operator>(const HeapEntry& o) const {
    if (key != o.key) return key > o.key;
    if (node != o.node) return node > o.node;
    return parent > o.parent;
  }
};

}  // namespace

std::vector<Eigen::VectorXd> ShortcutPath(const std::vector<Eigen::VectorXd>& path,
                                          const collision::MotionChecker& motion) {
  if (path.size() <= 2) return path;
  std::vector<Eigen::VectorXd> out{path.front()};
  size_t i = 0;
  while (i + 1 < path.size()) {
    size_t j = i + 1;  // always reachable: the path's own edge
    while (j + 1 < path.size() && motion.IsInteriorFree(path[i], path[j + 1])) ++j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

absl::StatusOr<EdgeCosts> EstimateEdgeCosts(const Roadmap& roadmap,
                                            const collision::MotionChecker& motion,
                                            const std::vector<Eigen::VectorXd>& configs,
                                            const std::vector<std::pair<int, int>>& pairs,
                                            const EdgeCostOptions& options,
                                            const common::Termination& stop,
                                            const common::ProgressSink& progress) {
  const auto start = std::chrono::steady_clock::now();
  const kinematics::JointSpace& space = motion.space();
  const int num_configs = static_cast<int>(configs.size());
  for (const auto& [a, b] : pairs) {
    if (a < 0 || b < 0 || a >= num_configs || b >= num_configs || a == b) {
      return absl::InvalidArgumentError(
          absl::StrCat("edge costs: pair (", a, ", ", b, ") is not two distinct configurations"));
    }
  }
  // Only the configurations the pairs name are checked and attached: lazy callers pass
  // thousands of configurations and a handful of pairs.
  std::vector<char> used(num_configs, 0);
  for (const auto& [a, b] : pairs) used[a] = used[b] = 1;
  for (int i = 0; i < num_configs; ++i) {
    if (used[i] && !motion.checker().IsFree(configs[i])) {
      return absl::InvalidArgumentError(
          absl::StrCat("edge costs: configuration ", i, " is in collision"));
    }
  }
  const long checks_before = motion.checker().num_checks();
  const int unknown_before = roadmap.CountEdges(EdgeState::kUnknown);

  // Attach every configuration to its nearest roadmap nodes.
  std::vector<Attachment> attach(num_configs);
  const double attach_radius = options.attach_radius_factor * roadmap.connection_radius();
  for (int i = 0; i < num_configs; ++i) {
    if (!used[i]) continue;
    attach[i].nodes = roadmap.Near(configs[i], attach_radius, options.attach_neighbours);
    attach[i].state = std::make_unique<std::atomic<uint8_t>[]>(attach[i].nodes.size());
    for (size_t k = 0; k < attach[i].nodes.size(); ++k) attach[i].state[k].store(0);
  }

  // Group pairs by their first configuration: one search per source.
  EdgeCosts out;
  out.estimates.resize(pairs.size());
  std::vector<std::vector<int>> by_source(num_configs);
  for (size_t p = 0; p < pairs.size(); ++p)
    by_source[pairs[p].first].push_back(static_cast<int>(p));
  std::vector<int> sources;
  for (int s = 0; s < num_configs; ++s) {
    if (!by_source[s].empty()) sources.push_back(s);
  }

  const int n = roadmap.num_nodes();
  std::atomic<long> searches{0};
  std::atomic<size_t> done_sources{0};
  std::mutex progress_mutex;

  const auto solve_source = [&](int source, Scratch& scratch) {
    std::vector<int> slots;  // pair indices that need the roadmap
    for (int p : by_source[source]) {
      const int target = pairs[p].second;
      CostEstimate& est = out.estimates[p];
      if (options.try_straight && motion.IsInteriorFree(configs[source], configs[target])) {
        est.cost = space.Distance(configs[source], configs[target]);
        est.straight = true;
        est.path = {configs[source], configs[target]};
      } else {
        slots.push_back(p);
      }
    }
    if (slots.empty()) return;
    searches.fetch_add(1, std::memory_order_relaxed);
    if (scratch.dist.size() != static_cast<size_t>(n)) {
      scratch.dist.assign(n, kInf);
      scratch.parent.assign(n, -1);
      scratch.epoch.assign(n, 0);
      scratch.head.assign(n, -1);
      scratch.head_epoch.assign(n, 0);
    }
    const int epoch = ++scratch.current;
    scratch.links.clear();
    for (size_t t = 0; t < slots.size(); ++t) {
      const Attachment& at = attach[pairs[slots[t]].second];
      for (size_t k = 0; k < at.nodes.size(); ++k) {
        const int u = at.nodes[k].first;
        if (scratch.head_epoch[u] != epoch) {
          scratch.head_epoch[u] = epoch;
          scratch.head[u] = -1;
        }
        scratch.links.push_back(
            {static_cast<int>(t), static_cast<int>(k), at.nodes[k].second, scratch.head[u]});
        scratch.head[u] = static_cast<int>(scratch.links.size()) - 1;
      }
    }
    std::vector<double> target_cost(slots.size(), kInf);
    std::vector<int> target_parent(slots.size(), -1);
    size_t remaining = slots.size();

    // A*: a node's key adds its joint distance to the nearest of the source's targets, a
    // bound on what remains (the metric's triangle inequality keeps it consistent), so the
    // search, and the edges it checks, stay between the source and its targets. With many
    // targets round a source the bound costs more than it saves: plain Dijkstra (bound 0).
    const bool bounded = slots.size() <= kMaxBoundedTargets;
    const auto remaining_bound = [&](int u) {
      if (!bounded) return 0.0;
      double bound = kInf;
      for (int p : slots) {
        bound = std::min(bound, space.Distance(roadmap.node(u), configs[pairs[p].second]));
      }
      return bound;
    };
    std::priority_queue<HeapEntry, std::vector<HeapEntry>, std::greater<>> heap;
    const Attachment& src = attach[source];
    for (size_t k = 0; k < src.nodes.size(); ++k) {
      const int u = src.nodes[k].first;
      const double cost = src.nodes[k].second;
      heap.push({cost + remaining_bound(u), cost, u, -1 - static_cast<int>(k), -1});
    }
    long pops = 0;
    while (!heap.empty() && remaining > 0) {
      if ((++pops & 1023) == 0 && stop.ShouldStop()) return;
      const HeapEntry e = heap.top();
      heap.pop();
      if (e.node >= n) {
        const int t = e.node - n;
        if (target_cost[t] < kInf) continue;
        const int target = pairs[slots[t]].second;
        const int k = e.via;
        if (!AttachValid(attach[target], k, configs[target], roadmap, motion)) continue;
        target_cost[t] = e.cost;
        target_parent[t] = e.parent;
        --remaining;
        continue;
      }
      const int u = e.node;
      if (scratch.epoch[u] == epoch) continue;
      const bool valid = e.parent < 0
                             ? AttachValid(src, static_cast<size_t>(-1 - e.parent), configs[source],
                                           roadmap, motion)
                             : roadmap.EnsureValid(roadmap.edge_of(e.via), e.parent, u, motion);
      if (!valid) continue;
      scratch.epoch[u] = epoch;
      scratch.dist[u] = e.cost;
      scratch.parent[u] = e.parent;
      if (scratch.head_epoch[u] == epoch) {
        for (int l = scratch.head[u]; l >= 0; l = scratch.links[l].next) {
          const auto& link = scratch.links[l];
          if (target_cost[link.target_slot] == kInf) {
            const double cost = e.cost + link.length;
            heap.push({cost, cost, n + link.target_slot, u, link.attach_index});
          }
        }
      }
      for (size_t k = roadmap.neighbours_begin(u); k < roadmap.neighbours_end(u); ++k) {
        const int v = roadmap.neighbour(k);
        if (scratch.epoch[v] == epoch || roadmap.state(roadmap.edge_of(k)) == EdgeState::kInvalid) {
          continue;
        }
        const double cost = e.cost + roadmap.length(k);
        heap.push({cost + remaining_bound(v), cost, v, u, static_cast<int>(k)});
      }
    }
    for (size_t t = 0; t < slots.size(); ++t) {
      CostEstimate& est = out.estimates[slots[t]];
      const int target = pairs[slots[t]].second;
      if (target_cost[t] == kInf) {
        est.reason = src.nodes.empty() || attach[target].nodes.empty()
                         ? "a configuration has no roadmap node within the attach radius"
                         : "no collision-free path through the roadmap";
        continue;
      }
      std::vector<Eigen::VectorXd> reversed{configs[target]};
      for (int u = target_parent[t]; u >= 0; u = scratch.parent[u])
        reversed.push_back(roadmap.node(u));
      reversed.push_back(configs[source]);
      est.path.assign(reversed.rbegin(), reversed.rend());
      if (options.shortcut) est.path = ShortcutPath(est.path, motion);
      est.cost = space.PathLength(est.path);
    }
  };

  // One Dijkstra scratch space per worker, reused across the sources it handles.
  const int threads = common::ResolveThreads(options.num_threads, static_cast<int>(sources.size()));
  std::vector<Scratch> scratch(threads);
  common::ParallelFor(static_cast<int>(sources.size()), threads, [&](int i, int worker) {
    if (stop.ShouldStop()) return;
    solve_source(sources[i], scratch[worker]);
    const size_t finished = done_sources.fetch_add(1) + 1;
    if (progress && (finished % 16 == 0 || finished == sources.size())) {
      std::lock_guard lock(progress_mutex);
      progress({"edge costs", static_cast<double>(finished), static_cast<double>(sources.size()),
                kInf, absl::StrCat(finished, " of ", sources.size(), " sources")});
    }
  });
  TASKSEQ_RETURN_IF_ERROR(common::StopStatus(stop, "edge costs"));

  out.stats.pairs = static_cast<long>(pairs.size());
  for (const CostEstimate& est : out.estimates) {
    if (est.straight) {
      ++out.stats.straight;
    } else if (est.cost < kInf) {
      ++out.stats.via_roadmap;
    } else {
      ++out.stats.no_path;
    }
  }
  out.stats.searches = searches.load();
  out.stats.edges_checked = unknown_before - roadmap.CountEdges(EdgeState::kUnknown);
  out.stats.collision_checks = motion.checker().num_checks() - checks_before;
  out.stats.time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace taskseq::roadmap
