#include "core/roadmap/edge_costs.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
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

// One search's scratch space, reused across the sources a thread handles.
struct Scratch {
  std::vector<int> parent;  // roadmap node, or -1 - k for the source's attachment k
  std::vector<int> via;     // neighbour-list entry of the roadmap edge from the parent, or -1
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
  int via;      // neighbour-list entry of the roadmap edge, or the target's attachment, or -1
  bool operator>(const HeapEntry& o) const {
    if (key != o.key) return key > o.key;
    if (node != o.node) return node > o.node;
    return parent > o.parent;
  }
};

// Shortest paths through the roadmap from one source configuration to its targets. LazySP
// (Dellin & Srinivasa 2016): each round searches as if every edge not yet known blocked were
// free and checks only the edges of the paths it found; a path whose edges all check out is
// the shortest (every other path was at least as long even optimistically), a blocked edge
// is cached and the next round routes round it. In clutter a round costs a few edge checks
// where settling a node costs one. Past `lazy_rounds` the search checks each edge as it
// settles a node through it (EdgeCostOptions::lazy_rounds), which bounds the checks by the
// nodes it reaches.
class SourceSearch {
 public:
  SourceSearch(const Roadmap& roadmap, const collision::MotionChecker& motion,
               const std::vector<Eigen::VectorXd>& configs, const std::vector<Attachment>& attach,
               int source, std::vector<int> targets, int lazy_rounds, Scratch& scratch,
               const common::Termination& stop)
      : roadmap_(roadmap),
        motion_(motion),
        configs_(configs),
        attach_(attach),
        source_(source),
        targets_(std::move(targets)),
        lazy_rounds_(lazy_rounds),
        scratch_(scratch),
        stop_(stop),
        found_cost_(targets_.size(), kInf),
        found_parent_(targets_.size(), -1),
        found_attach_(targets_.size(), -1),
        paths_(targets_.size()) {}

  // Finds every target's path, or that it has none; false when `stop` tripped first.
  bool Run(long& rounds) {
    std::vector<int> open(targets_.size());
    std::iota(open.begin(), open.end(), 0);
    for (int round = 0; !open.empty(); ++round) {
      const bool lazy = round < lazy_rounds_;
      ++rounds;
      if (!Search(open, lazy)) return false;
      std::vector<int> unconfirmed;
      for (int t : open) {
        if (stop_.ShouldStop()) return false;
        if (found_cost_[t] == kInf) continue;  // no path even through unchecked edges
        if (!lazy || PathChecksOut(t)) {
          paths_[t] = FoundPath(t);
        } else {
          unconfirmed.push_back(t);
        }
      }
      open = std::move(unconfirmed);
    }
    return true;
  }

  // Target slot t's path from the source (empty: none).
  std::vector<Eigen::VectorXd>& path(int t) { return paths_[t]; }

 private:
  // Whether the search may pass a roadmap edge or attachment whose verdict is `state`:
  // lazily anything not known blocked; otherwise only what checks out (`check`).
  template <typename Check>
  static bool Passable(uint8_t state, bool lazy, Check check) {
    if (state != 0) return state == 1;
    return lazy || check();
  }

  bool AttachPassable(int config, int k, bool lazy) const {
    const Attachment& at = attach_[config];
    return Passable(at.state[k].load(std::memory_order_relaxed), lazy,
                    [&] { return AttachValid(at, k, configs_[config], roadmap_, motion_); });
  }

  bool EdgePassable(size_t entry, int a, int b, bool lazy) const {
    const int edge = roadmap_.edge_of(entry);
    return Passable(static_cast<uint8_t>(roadmap_.state(edge)), lazy,
                    [&] { return roadmap_.EnsureValid(edge, a, b, motion_); });
  }

  // One A* (Dijkstra with many targets) towards the `open` target slots; false if stopped.
  bool Search(const std::vector<int>& open, bool lazy) {
    const int n = roadmap_.num_nodes();
    if (scratch_.parent.size() != static_cast<size_t>(n)) {
      scratch_.parent.assign(n, -1);
      scratch_.via.assign(n, -1);
      scratch_.epoch.assign(n, 0);
      scratch_.head.assign(n, -1);
      scratch_.head_epoch.assign(n, 0);
    }
    const int epoch = ++scratch_.current;
    scratch_.links.clear();
    for (int t : open) {
      const Attachment& at = attach_[targets_[t]];
      found_cost_[t] = kInf;
      for (size_t k = 0; k < at.nodes.size(); ++k) {
        const int u = at.nodes[k].first;
        if (scratch_.head_epoch[u] != epoch) {
          scratch_.head_epoch[u] = epoch;
          scratch_.head[u] = -1;
        }
        scratch_.links.push_back({t, static_cast<int>(k), at.nodes[k].second, scratch_.head[u]});
        scratch_.head[u] = static_cast<int>(scratch_.links.size()) - 1;
      }
    }
    size_t remaining = open.size();
    // A*: a node's key adds its joint distance to the nearest open target, a bound on what
    // remains (the metric's triangle inequality keeps it consistent), so the search stays
    // between the source and its targets. With many targets round a source the bound costs
    // more than it saves: plain Dijkstra (bound 0).
    const bool bounded = open.size() <= kMaxBoundedTargets;
    const kinematics::JointSpace& space = motion_.space();
    const auto remaining_bound = [&](int u) {
      if (!bounded) return 0.0;
      double bound = kInf;
      for (int t : open) {
        bound = std::min(bound, space.Distance(roadmap_.node(u), configs_[targets_[t]]));
      }
      return bound;
    };
    std::priority_queue<HeapEntry, std::vector<HeapEntry>, std::greater<>> heap;
    const Attachment& src = attach_[source_];
    for (size_t k = 0; k < src.nodes.size(); ++k) {
      const int u = src.nodes[k].first;
      const double cost = src.nodes[k].second;
      heap.push({cost + remaining_bound(u), cost, u, -1 - static_cast<int>(k), -1});
    }
    long pops = 0;
    while (!heap.empty() && remaining > 0) {
      if ((++pops & 63) == 0 && stop_.ShouldStop()) return false;
      const HeapEntry e = heap.top();
      heap.pop();
      if (e.node >= n) {
        const int t = e.node - n;
        if (found_cost_[t] < kInf || !AttachPassable(targets_[t], e.via, lazy)) continue;
        found_cost_[t] = e.cost;
        found_parent_[t] = e.parent;
        found_attach_[t] = e.via;
        --remaining;
        continue;
      }
      const int u = e.node;
      if (scratch_.epoch[u] == epoch) continue;
      const bool passable = e.parent < 0 ? AttachPassable(source_, -1 - e.parent, lazy)
                                         : EdgePassable(e.via, e.parent, u, lazy);
      if (!passable) continue;
      scratch_.epoch[u] = epoch;
      scratch_.parent[u] = e.parent;
      scratch_.via[u] = e.via;
      if (scratch_.head_epoch[u] == epoch) {
        for (int l = scratch_.head[u]; l >= 0; l = scratch_.links[l].next) {
          const auto& link = scratch_.links[l];
          if (found_cost_[link.target_slot] == kInf) {
            const double cost = e.cost + link.length;
            heap.push({cost, cost, n + link.target_slot, u, link.attach_index});
          }
        }
      }
      for (size_t k = roadmap_.neighbours_begin(u); k < roadmap_.neighbours_end(u); ++k) {
        const int v = roadmap_.neighbour(k);
        if (scratch_.epoch[v] == epoch ||
            roadmap_.state(roadmap_.edge_of(k)) == EdgeState::kInvalid) {
          continue;
        }
        const double cost = e.cost + roadmap_.length(k);
        heap.push({cost + remaining_bound(v), cost, v, u, static_cast<int>(k)});
      }
    }
    return true;
  }

  // Checks the edges of target slot t's path, from both ends inwards (blocked edges sit by
  // the task configurations, near the obstacles, as often as anywhere), until one is blocked.
  bool PathChecksOut(int t) const {
    // The path's steps from the target back: the step into node u from scratch_.parent[u]
    // (through neighbour entry scratch_.via[u]); u = -1 stands for the target's attachment.
    std::vector<int> steps{-1};
    for (int u = found_parent_[t]; u >= 0; u = scratch_.parent[u]) steps.push_back(u);
    const auto step_passable = [&](int u) {
      if (u < 0) return AttachPassable(targets_[t], found_attach_[t], false);
      const int parent = scratch_.parent[u];
      return parent < 0 ? AttachPassable(source_, -1 - parent, false)
                        : EdgePassable(scratch_.via[u], parent, u, false);
    };
    for (size_t lo = 0, hi = steps.size(); lo < hi;) {
      // A step may be thousands of checks at a fine resolution: stop between them.
      if (stop_.ShouldStop()) return false;
      if (!step_passable(steps[lo++])) return false;
      if (lo < hi && !step_passable(steps[--hi])) return false;
    }
    return true;
  }

  // Target slot t's path as found: source, roadmap nodes, target.
  std::vector<Eigen::VectorXd> FoundPath(int t) const {
    std::vector<Eigen::VectorXd> reversed{configs_[targets_[t]]};
    for (int u = found_parent_[t]; u >= 0; u = scratch_.parent[u]) {
      reversed.push_back(roadmap_.node(u));
    }
    reversed.push_back(configs_[source_]);
    return {reversed.rbegin(), reversed.rend()};
  }

  const Roadmap& roadmap_;
  const collision::MotionChecker& motion_;
  const std::vector<Eigen::VectorXd>& configs_;
  const std::vector<Attachment>& attach_;
  const int source_;
  const std::vector<int> targets_;  // configuration per slot
  const int lazy_rounds_;
  Scratch& scratch_;
  const common::Termination& stop_;
  std::vector<double> found_cost_;  // per slot, this round
  std::vector<int> found_parent_;   // the roadmap node the target was reached from
  std::vector<int> found_attach_;   // through the target's attachment k
  std::vector<std::vector<Eigen::VectorXd>> paths_;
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

  std::atomic<long> searches{0};
  std::atomic<size_t> done_sources{0};
  std::mutex progress_mutex;

  const auto solve_source = [&](int source, Scratch& scratch) {
    std::vector<int> slots;  // pair indices that need the roadmap
    for (int p : by_source[source]) {
      if (stop.ShouldStop()) return;  // the stage's result is dropped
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
    std::vector<int> targets;
    targets.reserve(slots.size());
    for (int p : slots) targets.push_back(pairs[p].second);
    SourceSearch search(roadmap, motion, configs, attach, source, std::move(targets),
                        options.lazy_rounds, scratch, stop);
    long rounds = 0;
    const bool finished = search.Run(rounds);
    searches.fetch_add(rounds, std::memory_order_relaxed);
    if (!finished) return;
    for (size_t t = 0; t < slots.size(); ++t) {
      CostEstimate& est = out.estimates[slots[t]];
      std::vector<Eigen::VectorXd>& path = search.path(static_cast<int>(t));
      if (path.empty()) {
        est.reason = attach[source].nodes.empty() || attach[pairs[slots[t]].second].nodes.empty()
                         ? "a configuration has no roadmap node within the attach radius"
                         : "no collision-free path through the roadmap";
        continue;
      }
      est.path = options.shortcut ? ShortcutPath(path, motion) : std::move(path);
      est.cost = space.PathLength(est.path);
    }
  };

  // One search scratch space per worker, reused across the sources it handles.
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
