#include "core/gtsp/solver.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "absl/strings/str_cat.h"
#include "core/common/parallel_for.h"
#include "core/common/random.h"
#include "core/common/stop_status.h"
#include "core/gtsp/exact_solver.h"

namespace taskseq::gtsp {

namespace {

using common::Rng;
using common::StopReason;
using common::Termination;
using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Effort parameters derived from the mode.
struct Effort {
  int cold_trials;
  int warm_restarts;
  int iterations_per_cluster;  // per warm restart
  double stall_fraction;       // a restart ends after this fraction of its budget w/o gain
  double removal_fraction;     // at most this fraction of the clusters is removed at once
};

// Above this many clusters the default mode runs kLargeColdTrials cold trials, not 4, and
// the thorough mode kLargeThoroughTrials, not 10.
constexpr int kLargeClusters = 100;
// Beyond 100 clusters trials end in a few deep basins (on 134gr666 the best of 8 trials was
// 0.452, 0.452, 0.066, 0 and 0 % above the best known for seeds 1-5), so the best of more trials
// is what gains: 4 -> 16 trials took its mean gap over 5 seeds from 0.375 to 0.013 %.
constexpr int kLargeColdTrials = 16;
// So in the thorough mode: 10 -> 20 trials took 107si535 from the best known on 4 seeds of 5
// to all 5, and its longest solve (217vm1084, 149 s) stays within GLKH's wall time (188-286 s).
constexpr int kLargeThoroughTrials = 20;

Effort EffortOf(GtspMode mode, int num_clusters) {
  switch (mode) {
    case GtspMode::kFast:
      return {2, 2, 30, 0.25, 0.1};
    case GtspMode::kThorough:
      return {num_clusters > kLargeClusters ? kLargeThoroughTrials : 10, 5, 150, 0.33, 0.4};
    case GtspMode::kDefault:
      break;
  }
  return {num_clusters > kLargeClusters ? kLargeColdTrials : 4, 3, 60, 0.5, 0.3};
}

// Costs as the search sees them: missing edges become a large finite penalty, so that
// arithmetic never meets inf - inf and the search minimises the number of missing edges.
// Dense instances also get a transposed copy (so both lookups of an insertion read one
// row) and, per cluster, the cheapest cost to and from every vertex: the lower bounds that
// prune insertion positions.
class CostView {
 public:
  // Built whole unless `stop` trips first (a few thousand vertices take a few hundred ms,
  // polled once per row): then complete() is false and the view must not be used.
  CostView(const GtspInstance& instance, const Termination& stop) : instance_(instance) {
    const size_t n = instance.num_vertices();
    penalty_ = PenaltyOf(instance);
    if (instance.storage() == CostStorage::kDense) {
      // Filled row by row, not resized first: touching 100 MiB of fresh pages at once
      // would hold up a stop for tens of ms.
      dense_.reserve(n * n);
      for (size_t u = 0; u < n; ++u) {
        if (stop.ShouldStop()) return;
        for (size_t v = 0; v < n; ++v) {
          dense_.push_back(WithPenalty(instance.Cost(static_cast<int>(u), static_cast<int>(v))));
        }
      }
      // A symmetric matrix is its own transpose.
      if (!instance.symmetric()) {
        dense_t_.reserve(n * n);
        for (size_t v = 0; v < n; ++v) {
          if (stop.ShouldStop()) return;
          for (size_t u = 0; u < n; ++u) dense_t_.push_back(dense_[u * n + v]);
        }
      }
      if (!BuildSetBounds(stop)) return;
    }
    if (instance.storage() == CostStorage::kSparse && !instance.symmetric()) {
      in_.resize(n);
      for (int u = 0; u < instance.num_vertices(); ++u) {
        const auto [b, e] = instance.OutNeighbours(u);
        for (const int* it = b; it != e; ++it) in_[*it].push_back(u);
      }
    }
    if (!BuildNeighbourLists(stop)) return;
    complete_ = true;
  }

  // Whether the constructor built it whole (its stop did not trip).
  bool complete() const { return complete_; }

  // Whether costs set in place in the instance since this view was built can be mended into
  // it: not when they moved the largest finite cost, which scales the penalty.
  bool CanMend() const {
    return dense() && instance_.symmetric() && PenaltyOf(instance_) == penalty_;
  }

  // Takes in `edges` (CanMend() holds): their entries, the cluster bounds they enter and
  // their ends' neighbour lists, each as the constructor computes it.
  void Mend(const std::vector<GtspEdge>& edges) {
    const size_t n = instance_.num_vertices();
    std::vector<int> ends;
    for (const GtspEdge& e : edges) {
      if (e.from == e.to) continue;
      dense_[Offset(e.from) + e.to] = dense_[Offset(e.to) + e.from] = WithPenalty(e.cost);
      ends.push_back(e.from);
      ends.push_back(e.to);
    }
    for (const GtspEdge& e : edges) {
      if (e.from == e.to) continue;
      SetBound(instance_.cluster_of(e.to), e.from);
      SetBound(instance_.cluster_of(e.from), e.to);
    }
    std::sort(ends.begin(), ends.end());
    ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
    std::vector<std::pair<double, int>> scratch;
    scratch.reserve(n);
    for (const int u : ends) FindNeighbours(u, scratch);
  }

  double operator()(int u, int v) const {
    if (!dense_.empty()) return dense_[static_cast<size_t>(u) * instance_.num_vertices() + v];
    return SparseCost(u, v);
  }

  bool dense() const { return !dense_.empty(); }
  bool sparse() const { return instance_.storage() == CostStorage::kSparse; }

  // Dense only: row v (costs v -> *) and column v (costs * -> v).
  const double* Row(int v) const { return dense_.data() + Offset(v); }
  const double* Col(int v) const {
    return (dense_t_.empty() ? dense_.data() : dense_t_.data()) + Offset(v);
  }

  // A cluster's bounds on a dense view: the cheapest cost from every vertex u into the
  // cluster, to[u], and out of it to u, from[u].
  struct SetBounds {
    const float* to;
    const float* from;
    // A lower bound on the cost of putting a vertex of the cluster between a and b, whose
    // edge costs `edge`: no vertex of the cluster can do better there.
    double OfPlace(int a, int b, double edge) const {
      return static_cast<double>(to[a]) + from[b] - edge;
    }
  };
  SetBounds BoundsOf(int s) const {
    return {to_set_.data() + Offset(s),
            (from_set_.empty() ? to_set_.data() : from_set_.data()) + Offset(s)};
  }

  // Sparse only: out- and in-neighbours with finite cost.
  std::pair<const int*, const int*> Out(int u) const { return instance_.OutNeighbours(u); }
  std::pair<const int*, const int*> In(int u) const {
    if (in_.empty()) return instance_.OutNeighbours(u);
    return {in_[u].data(), in_[u].data() + in_[u].size()};
  }

  // The kNeighbours cheapest vertices of other clusters by min(c(u, v), c(v, u)), ascending.
  const std::vector<int>& Neighbours(int u) const { return neighbours_[u]; }

  size_t memory_bytes() const {
    size_t bytes = (dense_.capacity() + dense_t_.capacity()) * sizeof(double) +
                   (to_set_.capacity() + from_set_.capacity()) * sizeof(float);
    for (const auto& v : in_) bytes += v.capacity() * sizeof(int);
    for (const auto& v : neighbours_) bytes += v.capacity() * sizeof(int);
    return bytes;
  }

 private:
  static constexpr size_t kNeighbours = 10;

  static double PenaltyOf(const GtspInstance& instance) {
    return std::max(1.0, instance.max_finite_cost()) * (instance.num_clusters() + 1.0) * 4.0;
  }

  double WithPenalty(double cost) const { return std::isfinite(cost) ? cost : penalty_; }

  // Out of line, so that the dense lookup stays small enough to inline in the search loops.
  [[gnu::noinline]] double SparseCost(int u, int v) const {
    return WithPenalty(instance_.Cost(u, v));
  }

  size_t Offset(int row) const { return static_cast<size_t>(row) * instance_.num_vertices(); }

  static constexpr float kInfBound = std::numeric_limits<float>::infinity();

  // The largest float at most `x`. The cluster bounds are kept as floats rounded down: still
  // lower bounds, so the search prunes no position it would not have, in half the memory.
  static float RoundedDown(double x) {
    constexpr double kMax = std::numeric_limits<float>::max();
    if (x > kMax) return std::isinf(x) ? kInfBound : std::numeric_limits<float>::max();
    if (x < -kMax) return -kInfBound;
    const auto f = static_cast<float>(x);
    return static_cast<double>(f) > x ? std::nextafter(f, -kInfBound) : f;
  }

  // Dense only: for every cluster, the cheapest cost from and to each vertex. A symmetric
  // matrix's two are equal, so it keeps one. False when `stop` tripped first.
  bool BuildSetBounds(const Termination& stop) {
    const size_t n = instance_.num_vertices();
    const size_t m = instance_.num_clusters();
    const bool both = !instance_.symmetric();
    to_set_.resize(m * n);
    if (both) from_set_.resize(m * n);
    std::vector<double> to(n);
    std::vector<double> from(both ? n : 0);
    for (size_t s = 0; s < m; ++s) {
      std::fill(to.begin(), to.end(), kInf);
      std::fill(from.begin(), from.end(), kInf);
      for (int w : instance_.cluster(static_cast<int>(s))) {
        if (stop.ShouldStop()) return false;
        const double* row = Row(w);
        const double* col = Col(w);  // Row-wise reads either way.
        for (size_t u = 0; u < n; ++u) {
          to[u] = std::min(to[u], col[u]);
          if (both) from[u] = std::min(from[u], row[u]);
        }
      }
      for (size_t u = 0; u < n; ++u) {
        to_set_[s * n + u] = RoundedDown(to[u]);
        if (both) from_set_[s * n + u] = RoundedDown(from[u]);
      }
    }
    return true;
  }

  // Cluster s's bounds for vertex u, read again.
  void SetBound(int s, int u) {
    const bool both = !from_set_.empty();
    double to = kInf;
    double from = kInf;
    for (int w : instance_.cluster(s)) {
      to = std::min(to, Col(w)[u]);
      if (both) from = std::min(from, Row(w)[u]);
    }
    to_set_[Offset(s) + u] = RoundedDown(to);
    if (both) from_set_[Offset(s) + u] = RoundedDown(from);
  }

  // False when `stop` tripped first.
  bool BuildNeighbourLists(const Termination& stop) {
    const int n = instance_.num_vertices();
    neighbours_.assign(n, {});
    std::vector<std::pair<double, int>> scratch;
    for (int u = 0; u < n; ++u) {
      if (stop.ShouldStop()) return false;
      FindNeighbours(u, scratch);
    }
    return true;
  }

  // Vertex u's neighbour list; `scratch` is reused between calls.
  void FindNeighbours(int u, std::vector<std::pair<double, int>>& scratch) {
    scratch.clear();
    if (dense()) {
      FindDenseNeighbours(u, scratch);
      return;
    }
    const auto add = [&](int v) {
      if (instance_.cluster_of(v) == instance_.cluster_of(u)) return;
      scratch.emplace_back(
          instance_.symmetric() ? (*this)(u, v) : std::min((*this)(u, v), (*this)(v, u)), v);
    };
    if (sparse()) {
      for (auto [it, end] = Out(u); it != end; ++it) add(*it);
      for (auto [it, end] = In(u); it != end; ++it) add(*it);
      std::sort(scratch.begin(), scratch.end());
      scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
    } else {
      for (int v = 0; v < instance_.num_vertices(); ++v) add(v);
    }
    KeepNearest(u, scratch);
  }

  // FindNeighbours on a dense view. Most of a robot instance's entries are missing edges, all
  // at the penalty, above every finite cost: only the finite ones are ranked, and the list is
  // filled up with missing ones by vertex number, as a ranking of all of them would order them.
  void FindDenseNeighbours(int u, std::vector<std::pair<double, int>>& scratch) {
    const int n = instance_.num_vertices();
    const int cluster = instance_.cluster_of(u);
    const double* row = Row(u);
    const double* col = Col(u);
    const auto cost = [&](int v) { return std::min(row[v], col[v]); };
    for (int v = 0; v < n; ++v) {
      if (instance_.cluster_of(v) != cluster && cost(v) < penalty_) {
        scratch.emplace_back(cost(v), v);
      }
    }
    KeepNearest(u, scratch);
    for (int v = 0; v < n && neighbours_[u].size() < kNeighbours; ++v) {
      if (instance_.cluster_of(v) != cluster && cost(v) >= penalty_) neighbours_[u].push_back(v);
    }
  }

  // Vertex u's neighbour list: the kNeighbours first of `ranked` by (cost, vertex).
  void KeepNearest(int u, std::vector<std::pair<double, int>>& ranked) {
    const size_t k = std::min(kNeighbours, ranked.size());
    std::partial_sort(ranked.begin(), ranked.begin() + static_cast<long>(k), ranked.end());
    neighbours_[u].clear();
    for (size_t i = 0; i < k; ++i) neighbours_[u].push_back(ranked[i].second);
  }

  const GtspInstance& instance_;
  double penalty_ = 0.0;
  CostMatrix dense_;
  CostMatrix dense_t_;
  std::vector<float> to_set_;
  std::vector<float> from_set_;
  std::vector<std::vector<int>> in_;
  std::vector<std::vector<int>> neighbours_;
  bool complete_ = false;
};

// A candidate insertion: `vertex` right after the tour vertex `after` (-1: empty tour).
struct Insertion {
  double delta = kInf;
  int vertex = -1;
  int after = -1;
};

// One search thread's state: a tour with positions and edge costs, and scratch space.
class Search {
 public:
  Search(const GtspInstance& instance, const CostView& cost, const Termination& stop)
      : inst_(instance), c_(cost), stop_(stop), pos_(instance.num_vertices(), -1) {}

  // ---- tour bookkeeping -------------------------------------------------------------------

  void SetTour(const std::vector<int>& seq) {
    for (int v : seq_) pos_[v] = -1;
    seq_ = seq;
    edge_.resize(seq_.size());
    Refresh(0, static_cast<int>(seq_.size()));
  }
  const std::vector<int>& tour() const { return seq_; }
  bool InTour(int v) const { return pos_[v] >= 0; }

  double Cost() const {
    double total = 0.0;
    for (double e : edge_) total += e;
    return total;
  }

  int Next(int index) const { return index + 1 == static_cast<int>(seq_.size()) ? 0 : index + 1; }
  int Prev(int index) const { return index == 0 ? static_cast<int>(seq_.size()) - 1 : index - 1; }

  // An insertion or removal shifts the positions after it but changes only the edges at it:
  // the others move with their vertices.
  void InsertAfter(int after, int v) {
    const int index = seq_.empty() ? 0 : pos_[after] + 1;
    seq_.insert(seq_.begin() + index, v);
    edge_.insert(edge_.begin() + index, 0.0);
    Renumber(index, static_cast<int>(seq_.size()));
    SetEdge(Prev(index));
    SetEdge(index);
  }

  void RemoveAt(int index) {
    pos_[seq_[index]] = -1;
    seq_.erase(seq_.begin() + index);
    edge_.erase(edge_.begin() + index);
    Renumber(index, static_cast<int>(seq_.size()));
    if (!seq_.empty()) SetEdge(Prev(index));  // Prev(size()) is the last position too.
  }

  // Positions [first, last) and the edges out of positions first - 1 (cyclic) to last - 1:
  // what changes when the vertices at [first, last) do.
  void Refresh(int first, int last) {
    const int m = static_cast<int>(seq_.size());
    if (first >= last) return;
    Renumber(first, last);
    SetEdge((first + m - 1) % m);
    for (int i = first; i < last; ++i) SetEdge(i);
  }

  void Renumber(int first, int last) {
    for (int i = first; i < last; ++i) pos_[seq_[i]] = i;
  }

  void SetEdge(int index) { edge_[index] = c_(seq_[index], seq_[Next(index)]); }

  // ---- insertion ----------------------------------------------------------------------------

  // Insertion noise (after GLNS's "add" noise): each delta d becomes d + eps * u * |d|,
  // u in [0, 1) a hash of (vertex, position) fixed per iteration; eps = 0 disables it.
  // Noise only raises costs, so the lower bounds stay valid.
  void SetNoise(double eps, uint64_t seed) {
    noise_eps_ = eps;
    noise_seed_ = seed;
  }

  double Noisy(double d, int v, int a) const {
    if (noise_eps_ == 0.0) return d;
    const uint64_t h = common::SplitMix64(noise_seed_ ^ (static_cast<uint64_t>(v) << 32) ^
                                          static_cast<uint64_t>(a));
    return d + noise_eps_ * static_cast<double>(h >> 11) * 0x1.0p-53 * std::abs(d);
  }

  // Updates `best` with the cheapest insertion of a vertex of `cluster` into the tour.
  // On a dense view `floor`, a lower bound on every insertion's cost, ends the search once
  // reached: the first insertion at that cost is the one a whole search would keep.
  void BestPlaceOfCluster(int cluster, Insertion& best, double floor = -kInf) const {
    const int m = static_cast<int>(seq_.size());
    const auto& vertices = inst_.cluster(cluster);
    if (m <= 1) {
      for (int v : vertices) {
        const double d = m == 0 ? 0.0 : c_(seq_[0], v) + c_(v, seq_[0]);
        if (d < best.delta) best = {d, v, m == 0 ? -1 : seq_[0]};
      }
      return;
    }
    if (c_.sparse() && SparsePlaceOfCluster(cluster, best)) return;
    if (c_.dense()) {
      // First the places next to each vertex's nearest tour neighbours: a tight bound early
      // makes the pruning below effective.
      for (int v : vertices) {
        int seen = 0;
        for (int w : c_.Neighbours(v)) {
          const int j = pos_[w];
          if (j < 0) continue;
          for (const int i : {Prev(j), j}) {
            const double d =
                Noisy(c_.Row(seq_[i])[v] + c_.Col(seq_[Next(i)])[v] - edge_[i], v, seq_[i]);
            if (d < best.delta) best = {d, v, seq_[i]};
          }
          if (++seen == 2) break;
        }
      }
      if (best.delta <= floor) return;
      ScanPlaces(vertices, c_.BoundsOf(cluster), floor, best);
      return;
    }
    for (int i = 0; i < m; ++i) {
      for (int v : vertices) {
        const double d = Noisy(c_(seq_[i], v) + c_(v, seq_[Next(i)]) - edge_[i], v, seq_[i]);
        if (d < best.delta) best = {d, v, seq_[i]};
      }
    }
  }

  // BestPlaceOfCluster's scan of every tour position on a dense view (two or more in the
  // tour), in order. It skips a position whose lower bound (`bounds`) cannot beat the best
  // so far. The best is kept in a local and the last position, whose edge wraps round, is
  // scanned on its own: this is the solver's hottest loop.
  void ScanPlaces(const std::vector<int>& vertices, CostView::SetBounds bounds, double floor,
                  Insertion& best) const {
    const int m = static_cast<int>(seq_.size());
    const int* seq = seq_.data();
    const double* edge = edge_.data();
    Insertion found = best;
    // All of position i, at a cost that beats the bound; true once the floor is reached.
    const auto scan = [&](int i, int a, int b) {
      const double* row_a = c_.Row(a);
      const double* col_b = c_.Col(b);
      for (int v : vertices) {
        const double d = Noisy(row_a[v] + col_b[v] - edge[i], v, a);
        if (d < found.delta) found = {d, v, a};
      }
      return found.delta <= floor;
    };
    const auto beats = [&](int i, int a, int b) {
      return bounds.OfPlace(a, b, edge[i]) < found.delta;
    };
    for (int i = 0; i + 1 < m; ++i) {
      if (beats(i, seq[i], seq[i + 1]) && scan(i, seq[i], seq[i + 1])) {
        best = found;
        return;
      }
    }
    if (beats(m - 1, seq[m - 1], seq[0])) scan(m - 1, seq[m - 1], seq[0]);
    best = found;
  }

  Insertion BestPlaceOfCluster(int cluster, double floor = -kInf) const {
    Insertion best;
    BestPlaceOfCluster(cluster, best, floor);
    return best;
  }

  // Sparse instances: only edges next to a tour vertex joined to v can be finite. Returns
  // false when no vertex of the cluster has such a neighbour (then every place misses edges).
  bool SparsePlaceOfCluster(int cluster, Insertion& best) const {
    bool any = false;
    for (int v : inst_.cluster(cluster)) {
      const auto consider = [&](int index) {
        const double d =
            Noisy(c_(seq_[index], v) + c_(v, seq_[Next(index)]) - edge_[index], v, seq_[index]);
        if (d < best.delta) best = {d, v, seq_[index]};
        any = true;
      };
      for (auto [it, end] = c_.Out(v); it != end; ++it) {
        if (pos_[*it] >= 0) consider(Prev(pos_[*it]));
      }
      for (auto [it, end] = c_.In(v); it != end; ++it) {
        if (pos_[*it] >= 0) consider(pos_[*it]);
      }
    }
    return any;
  }

  // Reinserts `clusters`. Each step ranks the pending clusters by their cheapest insertion
  // and takes a rank drawn with a power law: power > 0 favours the cheapest end (nearest),
  // power < 0 the dearest (farthest), 0 is uniform, and |power| >= 9 is strict.
  void Insert(const std::vector<int>& clusters, double power, Rng& rng) {
    pending_.clear();
    for (int c : clusters) pending_.push_back({c, BestPlaceOfCluster(c)});
    while (!pending_.empty()) {
      const size_t pick = PickPending(power, rng);
      const Insertion ins = pending_[pick].best;
      const int a = ins.after;
      const int b = seq_.empty() ? -1 : seq_[Next(pos_[a])];
      InsertAfter(a, ins.vertex);
      pending_[pick] = pending_.back();
      pending_.pop_back();
      // Only the edge (a, b) vanished; (a, x) and (x, b) are new: update incrementally.
      const int x = ins.vertex;
      const bool small = seq_.size() <= 2;
      const double ax = small ? 0.0 : c_(a, x);
      const double xb = small ? 0.0 : c_(x, b);
      for (Pending& p : pending_) {
        if (small) {
          p.best = BestPlaceOfCluster(p.cluster);
        } else if (p.best.after == a) {
          // Every other place costs at least the lost best: with the new places, a floor.
          Insertion on_new = p.best;
          UpdatePlace(on_new, p.cluster, a, x, b, ax, xb);
          p.best = BestPlaceOfCluster(p.cluster, on_new.delta);
        } else {
          UpdatePlace(p.best, p.cluster, a, x, b, ax, xb);
        }
      }
    }
  }

  // Insert's update of `best` for `cluster` once x went between a and b: the places on the two
  // new edges, whose costs are ax and xb. A dense view skips a place whose bound cannot beat
  // `best`: then no cost there can, however far `best` falls.
  void UpdatePlace(Insertion& best, int cluster, int a, int x, int b, double ax, double xb) const {
    if (!c_.dense()) {
      UpdatePlace(best, cluster, a, x, b, ax, xb, true, true, c_, c_);
      return;
    }
    const CostView::SetBounds bounds = c_.BoundsOf(cluster);
    const bool after_a = bounds.OfPlace(a, x, ax) < best.delta;
    const bool after_x = bounds.OfPlace(x, b, xb) < best.delta;
    if (!after_a && !after_x) return;
    UpdatePlace(
        best, cluster, a, x, b, ax, xb, after_a, after_x,
        [&](int u, int v) { return c_.Row(u)[v]; }, [&](int v, int u) { return c_.Col(u)[v]; });
  }

  // UpdatePlace at the places after a and after x that are asked for, with its reads of
  // c(u, v): `out(u, v)` along row u, `in(v, u)` along column u.
  template <typename Out, typename In>
  void UpdatePlace(Insertion& best, int cluster, int a, int x, int b, double ax, double xb,
                   bool after_a, bool after_x, const Out& out, const In& in) const {
    for (int v : inst_.cluster(cluster)) {
      if (after_a) {
        const double d1 = Noisy(out(a, v) + in(v, x) - ax, v, a);
        if (d1 < best.delta) best = {d1, v, a};
      }
      if (after_x) {
        const double d2 = Noisy(out(x, v) + in(v, b) - xb, v, x);
        if (d2 < best.delta) best = {d2, v, x};
      }
    }
  }

  size_t PickPending(double power, Rng& rng) {
    const size_t count = pending_.size();
    if (count == 1) return 0;
    if (std::abs(power) >= 9.0) {
      size_t pick = 0;
      for (size_t i = 1; i < count; ++i) {
        const bool better = power > 0 ? pending_[i].best.delta < pending_[pick].best.delta
                                      : pending_[i].best.delta > pending_[pick].best.delta;
        if (better) pick = i;
      }
      return pick;
    }
    if (power == 0.0) return rng.Below(count);
    order_.resize(count);
    for (size_t i = 0; i < count; ++i) order_[i] = static_cast<int>(i);
    const auto cheaper = [&](int x, int y) {
      const double dx = pending_[x].best.delta;
      const double dy = pending_[y].best.delta;
      return dx < dy || (dx == dy && pending_[x].cluster < pending_[y].cluster);
    };
    const size_t rank = PowerRank(count, std::abs(power), rng);
    if (rank < kFewRanks) {  // Mostly: see PickScored.
      return power > 0 ? Ranked(order_, rank, cheaper)
                       : Ranked(order_, rank, [&](int x, int y) { return cheaper(y, x); });
    }
    const size_t k = power > 0 ? rank : count - 1 - rank;
    std::nth_element(order_.begin(), order_.begin() + static_cast<long>(k), order_.end(), cheaper);
    return order_[k];
  }

  // A rank in [0, count): geometric with ratio 2^-power, so rank 0 is the most likely.
  static size_t PowerRank(size_t count, double power, Rng& rng) {
    const double ratio = std::pow(0.5, power);
    if (ratio >= 1.0) return rng.Below(count);
    double u = rng.Uniform() * (1.0 - std::pow(ratio, static_cast<double>(count))) / (1.0 - ratio);
    double bin = 1.0;
    for (size_t k = 0; k < count; ++k) {
      if (u < bin) return k;
      u -= bin;
      bin *= ratio;
    }
    return count - 1;
  }

  // ---- removal ------------------------------------------------------------------------------

  // Removes `count` clusters and appends their ids to `removed`.
  void RemoveSegment(int count, Rng& rng, std::vector<int>& removed) {
    int index = static_cast<int>(rng.Below(seq_.size()));
    for (int k = 0; k < count; ++k) {
      if (index >= static_cast<int>(seq_.size())) index = 0;
      removed.push_back(inst_.cluster_of(seq_[index]));
      RemoveAt(index);
    }
  }

  // Biased towards the vertices whose removal saves the most.
  void RemoveWorst(int count, double power, Rng& rng, std::vector<int>& removed) {
    // bypass_[i]: the cost of the edge that replaces seq_[i]'s two. A removal changes it only
    // for the two vertices beside the removed one.
    const auto bypass = [&](int i) { return c_(seq_[Prev(i)], seq_[Next(i)]); };
    bypass_.resize(seq_.size());
    for (int i = 0; i < static_cast<int>(seq_.size()); ++i) bypass_[i] = bypass(i);
    for (int k = 0; k < count; ++k) {
      const int m = static_cast<int>(seq_.size());
      scored_.resize(m);
      for (int i = 0; i < m; ++i) scored_[i] = {-(edge_[Prev(i)] + edge_[i] - bypass_[i]), i};
      const int index = PickScored(power, rng);
      removed.push_back(inst_.cluster_of(seq_[index]));
      RemoveAt(index);
      bypass_.erase(bypass_.begin() + index);
      if (m > 1) {
        // The vertices now before and at the gap.
        const int before = Prev(index);
        const int after = index == m - 1 ? 0 : index;
        bypass_[before] = bypass(before);
        bypass_[after] = bypass(after);
      }
    }
  }

  // A random seed vertex, then vertices close to a random already-removed one.
  void RemoveDistance(int count, double power, Rng& rng, std::vector<int>& removed) {
    removed_vertices_.clear();
    int index = static_cast<int>(rng.Below(seq_.size()));
    for (int k = 0; k < count; ++k) {
      if (k > 0) {
        const int seed = removed_vertices_[rng.Below(removed_vertices_.size())];
        const int m = static_cast<int>(seq_.size());
        scored_.resize(m);
        for (int i = 0; i < m; ++i) {
          scored_[i] = {std::min(c_(seed, seq_[i]), c_(seq_[i], seed)), i};
        }
        index = PickScored(power, rng);
      }
      removed_vertices_.push_back(seq_[index]);
      removed.push_back(inst_.cluster_of(seq_[index]));
      RemoveAt(index);
    }
  }

  // Returns the tour index at a power-law rank of scored_ (ascending); selection, not a sort.
  int PickScored(double power, Rng& rng) {
    const size_t count = scored_.size();
    const size_t rank = power == 0.0 ? rng.Below(count) : PowerRank(count, std::abs(power), rng);
    // Biased ranks are mostly within a few of an end: a pass that keeps the few there beats
    // a full selection. Each pair holds a distinct index, so the pair of rank k is one pair
    // whichever way it is found.
    if (rank < kFewRanks) {
      return power >= 0.0 ? Ranked(scored_, rank, std::less<>()).second
                          : Ranked(scored_, rank, std::greater<>()).second;
    }
    const size_t k = power >= 0.0 ? rank : count - 1 - rank;
    std::nth_element(scored_.begin(), scored_.begin() + static_cast<long>(k), scored_.end());
    return scored_[k].second;
  }

  static constexpr size_t kFewRanks = 8;

  // The item of `items` at `rank` (< kFewRanks) in the strict total order `before`, in one
  // pass that keeps the first rank + 1.
  template <typename T, typename Before>
  static T Ranked(const std::vector<T>& items, size_t rank, Before before) {
    std::array<T, kFewRanks> first{};
    size_t size = 0;
    for (const T& s : items) {
      if (size == rank + 1 && !before(s, first[rank])) continue;
      size_t j = size <= rank ? size++ : rank;
      for (; j > 0 && before(s, first[j - 1]); --j) first[j] = first[j - 1];
      first[j] = s;
    }
    return first[rank];
  }

  // ---- local search -------------------------------------------------------------------------

  // The shortest-path passes' layers: the clusters layers_[0, count), each vertex's cost and
  // parent stored for all layers in one array, layer k's from layer_first_[k].
  void LayOut(int count) {
    layer_first_.resize(count + 1);
    layer_first_[0] = 0;
    for (int k = 0; k < count; ++k) layer_first_[k + 1] = layer_first_[k] + layers_[k]->size();
    layer_cost_.resize(layer_first_[count]);
    layer_parent_.resize(layer_first_[count]);
  }
  double* LayerCost(int k) { return layer_cost_.data() + layer_first_[k]; }
  int* LayerParent(int k) { return layer_parent_.data() + layer_first_[k]; }

  // Layer k of a shortest path through the layers: the cheapest cost into each of its vertices
  // from a vertex of layer k - 1, and that vertex's index, the first on a tie. Row by row, so
  // that a dense instance's costs are read in order.
  void RelaxLayer(int k) {
    const std::vector<int>& prev = *layers_[k - 1];
    const std::vector<int>& here = *layers_[k];
    const double* prev_cost = LayerCost(k - 1);
    double* cost = LayerCost(k);
    int* parent = LayerParent(k);
    const int* to = here.data();
    const size_t count = here.size();
    std::fill(cost, cost + count, kInf);
    std::fill(parent, parent + count, -1);
    const auto relax = [&](size_t i, size_t j, double c) {
      if (c < cost[j]) {
        cost[j] = c;
        parent[j] = static_cast<int>(i);
      }
    };
    for (size_t i = 0; i < prev.size(); ++i) {
      const double base = prev_cost[i];
      if (c_.dense()) {
        const double* row = c_.Row(prev[i]);
        for (size_t j = 0; j < count; ++j) relax(i, j, base + row[to[j]]);
      } else {
        for (size_t j = 0; j < count; ++j) relax(i, j, base + c_(prev[i], to[j]));
      }
    }
  }

  // Layer k's costs from vertex `from` alone.
  void StartLayer(int k, int from) {
    const std::vector<int>& here = *layers_[k];
    double* cost = LayerCost(k);
    for (size_t j = 0; j < here.size(); ++j) cost[j] = c_(from, here[j]);
    std::fill(LayerParent(k), LayerParent(k) + here.size(), -1);
  }

  // Windowed re-optimisation: the vertices at the positions within kWindow of each focus
  // vertex, for their clusters and order, between fixed neighbours. Where clusters are large
  // the whole-tour pass costs |cluster|^2 per position; this touches only what a repair moved.
  bool ReoptimiseAround(const std::vector<int>& focus) {
    constexpr int kWindow = 2;
    static_assert(kWindowKeySize == 2 * kWindow + 3, "a key holds the window and its ends");
    const int m = static_cast<int>(seq_.size());
    const int len = 2 * kWindow + 1;
    if (m < len + 2) return ReoptimiseVertices();
    bool improved = false;
    for (int f : focus) {
      if (!InTour(f)) continue;
      const int first = ((pos_[f] - kWindow) % m + m) % m;
      const int a = seq_[(first + m - 1) % m];
      const int b = seq_[(first + len) % m];
      WindowKey key{};
      key[0] = a;
      for (int k = 0; k < len; ++k) key[k + 1] = seq_[(first + k) % m];
      key[len + 1] = b;
      WindowKey& known = known_optimal_[WindowSlot(key)];
      if (known == key) continue;  // This window was searched before: nothing to gain.
      double current = 0.0;
      for (int k = 0; k <= len; ++k) current += c_(key[k], key[k + 1]);
      // The window's clusters, looked up once: the pass reads each several times.
      layers_.resize(len);
      for (int k = 0; k < len; ++k) layers_[k] = &inst_.cluster(inst_.cluster_of(key[k + 1]));
      const auto layer = [&](int k) -> const std::vector<int>& { return *layers_[k]; };
      LayOut(len);
      StartLayer(0, a);
      for (int k = 1; k < len; ++k) RelaxLayer(k);
      const auto& last = layer(len - 1);
      const double* last_cost = LayerCost(len - 1);
      double best = kInf;
      int at = -1;
      for (size_t j = 0; j < last.size(); ++j) {
        const double cost = last_cost[j] + c_(last[j], b);
        if (cost < best) {
          best = cost;
          at = static_cast<int>(j);
        }
      }
      if (at < 0 || best >= current - 1e-9 * std::abs(current)) {
        known = key;
        continue;
      }
      best_seq_ = seq_;
      for (int k = len - 1; k >= 0; --k) {
        best_seq_[(first + k) % m] = layer(k)[at];
        key[k + 1] = best_seq_[(first + k) % m];
        at = LayerParent(k)[at];
      }
      SetTour(best_seq_);
      // The window now holds the path the search found best: searched again, it keeps it.
      known_optimal_[WindowSlot(key)] = key;
      improved = true;
    }
    return improved;
  }

  // A window of ReoptimiseAround as the vertices before, in and after it: what its search
  // depends on, so one searched before without gain need not be searched again.
  static constexpr int kWindowKeySize = 7;
  using WindowKey = std::array<int, kWindowKeySize>;
  static constexpr size_t kKnownWindows = 4096;

  static size_t WindowSlot(const WindowKey& key) {
    uint64_t h = 0;
    for (const int v : key) h = common::SplitMix64(h ^ static_cast<uint32_t>(v));
    return static_cast<size_t>(h & (kKnownWindows - 1));
  }

  // Exact best vertex per cluster for the current cluster order: a shortest path through
  // the layers, from every vertex of the smallest cluster. Returns true if it improved.
  bool ReoptimiseVertices() {
    const int m = static_cast<int>(seq_.size());
    if (m < 2) return false;
    int start = 0;
    for (int i = 1; i < m; ++i) {
      if (inst_.cluster(inst_.cluster_of(seq_[i])).size() <
          inst_.cluster(inst_.cluster_of(seq_[start])).size()) {
        start = i;
      }
    }
    // The clusters in tour order from `start`, looked up once: the passes below read each
    // layer several times per vertex of the start cluster.
    layers_.resize(m);
    for (int k = 0; k < m; ++k) {
      layers_[k] = &inst_.cluster(inst_.cluster_of(seq_[(start + k) % m]));
    }
    const auto layer = [&](int k) -> const std::vector<int>& { return *layers_[k]; };
    const double before = Cost();
    double best = before;
    best_seq_.clear();
    LayOut(m);
    const auto& last = layer(m - 1);
    const double* last_cost = LayerCost(m - 1);
    for (int s : layer(0)) {
      StartLayer(1, s);
      for (int k = 2; k < m; ++k) RelaxLayer(k);
      for (size_t j = 0; j < last.size(); ++j) {
        const double c = last_cost[j] + c_(last[j], s);
        if (c < best - 1e-9 * std::abs(best)) {
          best = c;
          best_seq_.assign(m, -1);
          best_seq_[0] = s;
          int at = static_cast<int>(j);
          for (int k = m - 1; k >= 1; --k) {
            best_seq_[k] = layer(k)[at];
            at = LayerParent(k)[at];
          }
        }
      }
    }
    if (best_seq_.empty()) return false;
    SetTour(best_seq_);
    return true;
  }

  // Moves each vertex of `focus` (all tour vertices if empty) to the best position, with
  // the best vertex of its cluster, where that helps.
  bool MoveToBestPosition(const std::vector<int>& focus, Rng& rng) {
    if (seq_.size() < 3) return false;
    bool improved = false;
    order_.assign(focus.empty() ? seq_.begin() : focus.begin(),
                  focus.empty() ? seq_.end() : focus.end());
    for (int k = static_cast<int>(order_.size()) - 1; k > 0; --k) {
      std::swap(order_[k], order_[rng.Below(k + 1)]);
    }
    for (int v : order_) {
      const int index = pos_[v];
      if (index < 0) continue;
      const int p = seq_[Prev(index)];
      const double saving = edge_[Prev(index)] + edge_[index] - c_(p, seq_[Next(index)]);
      RemoveAt(index);
      const Insertion best = BestPlaceOfCluster(inst_.cluster_of(v));
      if (best.delta < saving - 1e-9 * std::abs(saving)) {
        InsertAfter(best.after, best.vertex);
        improved = true;
      } else {
        InsertAfter(p, v);
      }
    }
    return improved;
  }

  // 2-opt on symmetric instances (a reversal keeps their costs), with neighbour lists:
  // the move adds edge (a, c) for c among a's nearest, so (a, c) must beat (a, b).
  bool TwoOpt() {
    const int m = static_cast<int>(seq_.size());
    if (m < 4 || !inst_.symmetric()) return false;
    bool improved = false;
    for (bool again = true; again;) {
      again = false;
      for (int i = 0; i < m; ++i) {
        const int a = seq_[i];
        const int b = seq_[Next(i)];
        const double ab = edge_[i];
        for (int c : c_.Neighbours(a)) {
          const int j = pos_[c];
          if (j < 0) continue;
          const double ac = c_(a, c);
          if (ac >= ab) break;
          const int d = seq_[Next(j)];
          if (c == b || d == a) continue;
          const double delta = ac + c_(b, d) - ab - edge_[j];
          if (delta < -1e-9 * (ab + 1.0)) {
            // New edges (a, c) and (b, d): reverse the path b..c (or d..a, the same move).
            const int lo = std::min(i, j);
            const int hi = std::max(i, j);
            std::reverse(seq_.begin() + lo + 1, seq_.begin() + hi + 1);
            Refresh(lo + 1, hi + 1);
            improved = again = true;
            break;
          }
        }
      }
    }
    return improved;
  }

  // Or-opt: moves a segment of 1 to 3 clusters, in its orientation, to a place where its
  // first vertex follows one of its neighbours. Works on asymmetric instances too.
  bool OrOpt() {
    const int m = static_cast<int>(seq_.size());
    if (m < 5) return false;
    bool improved = false;
    for (int length = 1; length <= 3; ++length) {
      for (int i = 0; i < m; ++i) {
        const int last_index = (i + length - 1) % m;
        const int first = seq_[i];
        const int last = seq_[last_index];
        const int p = seq_[Prev(i)];
        const int n = seq_[Next(last_index)];
        const double saving = edge_[Prev(i)] + edge_[last_index] - c_(p, n);
        if (saving <= 1e-9 * std::abs(saving)) continue;
        for (int a : c_.Neighbours(first)) {
          const int j = pos_[a];
          if (j < 0 || a == p || (j - i + m) % m < length) continue;
          const int b = seq_[Next(j)];
          const double delta = c_(a, first) + c_(last, b) - edge_[j];
          if (delta < saving - 1e-9 * std::abs(saving)) {
            MoveSegment(i, length, a);
            improved = true;
            break;
          }
        }
      }
    }
    return improved;
  }

  // Moves seq_[i .. i + length) (cyclic) to right after vertex `after`, outside it.
  void MoveSegment(int i, int length, int after) {
    const int m = static_cast<int>(seq_.size());
    best_seq_.clear();
    for (int k = 0; k < m - length; ++k) {
      const int v = seq_[(i + length + k) % m];
      best_seq_.push_back(v);
      if (v == after) {
        for (int t = 0; t < length; ++t) best_seq_.push_back(seq_[(i + t) % m]);
      }
    }
    SetTour(best_seq_);
  }

  // Local search around `focus` (the whole tour if empty): 2-opt, move-to-best-position
  // and exact vertex re-optimisation, repeated while they improve (at most `rounds`).
  void LocalSearch(const std::vector<int>& focus, int rounds, Rng& rng) {
    // Mean cluster sizes above 8 get the windowed pass between repairs.
    const bool windowed = !focus.empty() && inst_.num_vertices() > 8 * inst_.num_clusters();
    for (int round = 0; round < rounds; ++round) {
      bool improved = windowed ? ReoptimiseAround(focus) : ReoptimiseVertices();
      improved |= TwoOpt();
      improved |= OrOpt();
      improved |= MoveToBestPosition(focus, rng);
      if (!improved || stop_.ShouldStop()) break;
    }
  }

  // ---- construction -------------------------------------------------------------------------

  // Random-order best insertion of every cluster.
  void BuildRandom(Rng& rng) {
    SetTour({});
    std::vector<int> clusters(inst_.num_clusters());
    for (int c = 0; c < inst_.num_clusters(); ++c) clusters[c] = c;
    for (int k = static_cast<int>(clusters.size()) - 1; k > 0; --k) {
      std::swap(clusters[k], clusters[rng.Below(k + 1)]);
    }
    for (int c : clusters) {
      const Insertion ins = BestPlaceOfCluster(c);
      InsertAfter(ins.after, ins.vertex);
    }
  }

  // From a (possibly partial or stale) tour: unknown and repeated clusters are dropped,
  // missing ones inserted cheapest first.
  void BuildFrom(const std::vector<int>& warm, Rng& rng) {
    std::vector<int> seq;
    std::vector<bool> seen(inst_.num_clusters(), false);
    for (int v : warm) {
      if (v < 0 || v >= inst_.num_vertices() || seen[inst_.cluster_of(v)]) continue;
      seen[inst_.cluster_of(v)] = true;
      seq.push_back(v);
    }
    SetTour(seq);
    std::vector<int> missing;
    for (int c = 0; c < inst_.num_clusters(); ++c) {
      if (!seen[c]) missing.push_back(c);
    }
    Insert(missing, 10.0, rng);
  }

 private:
  struct Pending {
    int cluster;
    Insertion best;
  };
  const GtspInstance& inst_;
  const CostView& c_;
  const Termination& stop_;
  std::vector<int> seq_;
  std::vector<int> pos_;
  std::vector<double> edge_;  // edge_[i] = cost of seq_[i] -> seq_[i + 1] (cyclic)
  double noise_eps_ = 0.0;
  uint64_t noise_seed_ = 0;
  std::vector<Pending> pending_;
  std::vector<int> order_;
  std::vector<std::pair<double, int>> scored_;
  std::vector<double> bypass_;
  std::vector<int> removed_vertices_;
  std::vector<int> best_seq_;
  std::vector<const std::vector<int>*> layers_;  // the DP's clusters in tour order
  std::vector<size_t> layer_first_;
  std::vector<double> layer_cost_;
  std::vector<int> layer_parent_;
  // Windows known to gain nothing, one per slot (a later one takes its slot); -1: none.
  std::vector<WindowKey> known_optimal_ = std::vector<WindowKey>(kKnownWindows, WindowKey{-1});
};

// Shared between the trial threads: the global best and progress accounting.
struct Shared {
  const GtspOptions* options;
  const common::ProgressSink* progress;
  Clock::time_point start;
  std::mutex mutex;
  double best_cost = kInf;
  std::atomic<long> iterations{0};
  long iteration_budget = 0;
  Clock::time_point last_report;

  void Improved(double cost) {
    std::lock_guard lock(mutex);
    if (cost < best_cost) {
      best_cost = cost;
      ReportLocked(true);
    }
  }
  void Tick() {
    const long it = iterations.fetch_add(1, std::memory_order_relaxed) + 1;
    if ((it & 255) != 0) return;
    std::lock_guard lock(mutex);
    ReportLocked(false);
  }
  void ReportLocked(bool force) {
    if (!*progress) return;
    const auto now = Clock::now();
    if (!force && now - last_report < std::chrono::milliseconds(50)) return;
    last_report = now;
    common::ProgressEvent event;
    event.stage = "gtsp";
    event.total = static_cast<double>(std::max<long>(1, iteration_budget));
    event.done =
        std::min(event.total, static_cast<double>(iterations.load(std::memory_order_relaxed)));
    event.best_cost = best_cost;
    (*progress)(event);
  }
};

struct TrialResult {
  std::vector<int> tour;
  double cost = kInf;
  double found_at_s = 0.0;
  long iterations = 0;
};

// Adaptive roulette over heuristics: each weight moves toward its mean score per use.
class Roulette {
 public:
  explicit Roulette(int n) : weight_(n, 1.0), score_(n, 0.0), uses_(n, 0) {}
  int Pick(Rng& rng) const {
    double total = 0.0;
    for (double w : weight_) total += w;
    double u = rng.Uniform() * total;
    for (size_t i = 0; i < weight_.size(); ++i) {
      u -= weight_[i];
      if (u < 0.0) return static_cast<int>(i);
    }
    return static_cast<int>(weight_.size()) - 1;
  }
  void Score(int i, double s) {
    score_[i] += s;
    uses_[i] += 1;
  }
  void Update() {
    constexpr double kReaction = 0.2;
    double mean = 0.0;
    for (size_t i = 0; i < weight_.size(); ++i) {
      if (uses_[i] > 0) {
        weight_[i] = (1 - kReaction) * weight_[i] + kReaction * score_[i] / uses_[i];
      }
      mean += weight_[i];
      score_[i] = 0.0;
      uses_[i] = 0;
    }
    // Keep every heuristic alive and the weights on a fixed scale.
    mean /= static_cast<double>(weight_.size());
    for (double& w : weight_) w = std::max(w / std::max(mean, 1e-12), 0.1);
  }

 private:
  std::vector<double> weight_;
  std::vector<double> score_;
  std::vector<int> uses_;
};

// The heuristic menus, after GLNS: removal {distance, worst, segment} with powers, and
// insertion by power (nearest ... random ... farthest), each with or without noise.
constexpr double kRemovalPowers[] = {-0.5, 0.0, 0.5, 1.0, 10.0};
constexpr double kInsertionPowers[] = {10.0, 1.0, 0.5, 0.0, -0.5, -1.0, -10.0};
constexpr double kNoise = 0.5;

TrialResult RunTrial(const GtspInstance& instance, const CostView& cost, int trial,
                     const Effort& effort, long iterations_cap, Shared& shared,
                     const Termination& stop) {
  const GtspOptions& options = *shared.options;
  Rng rng(common::DeriveSeed(options.seed, static_cast<uint64_t>(trial)));
  Search search(instance, cost, stop);
  if (trial == 0 && !options.warm_start.empty()) {
    search.BuildFrom(options.warm_start, rng);
  } else {
    search.BuildRandom(rng);
  }
  search.LocalSearch({}, 5, rng);

  const int m = instance.num_clusters();
  TrialResult result;
  result.tour = search.tour();
  result.cost = search.Cost();
  result.found_at_s = std::chrono::duration<double>(Clock::now() - shared.start).count();
  shared.Improved(result.cost);

  constexpr int kRemovalKinds = 3;
  constexpr int kRemovalChoices = kRemovalKinds * std::size(kRemovalPowers);
  Roulette removal(kRemovalChoices);
  Roulette insertion(std::size(kInsertionPowers));
  Roulette noise(2);
  // Small instances are cheap per iteration: give them a floor of iterations.
  const long per_restart = std::max<long>(static_cast<long>(effort.iterations_per_cluster) * m,
                                          25L * effort.iterations_per_cluster);
  const auto stall_limit = static_cast<long>(effort.stall_fraction * per_restart);
  const int max_removals = std::clamp(static_cast<int>(std::lround(effort.removal_fraction * m)), 2,
                                      std::min(100, m - 1));
  // Occasionally accept any trial, to leave deep basins.
  const double random_accept = 10.0 / static_cast<double>(per_restart);
  std::vector<int> removed;
  std::vector<int> focus;

  for (int restart = 0; restart < effort.warm_restarts; ++restart) {
    std::vector<int> current = result.tour;
    double current_cost = result.cost;
    // Temperature: a tour 5% worse than the start is accepted half the time; it cools
    // geometrically to a 100th of that. Warm restarts start ten times cooler.
    const double t0 = 0.05 * current_cost / std::log(2.0);
    const double cooling =
        std::pow(0.01, 1.0 / static_cast<double>(std::max<long>(1, per_restart)));
    double temperature = restart == 0 ? t0 : 0.1 * t0;
    long since_improvement = 0;
    for (long it = 0; it < per_restart && since_improvement <= stall_limit; ++it) {
      if (iterations_cap > 0 && result.iterations >= iterations_cap) return result;
      if (stop.ShouldStop()) return result;
      ++result.iterations;
      shared.Tick();
      temperature *= cooling;

      const int r = removal.Pick(rng);
      const int ins = insertion.Pick(rng);
      const int noisy = noise.Pick(rng);
      const int count = 2 + static_cast<int>(rng.Below(max_removals - 1));
      search.SetTour(current);
      removed.clear();
      const double removal_power = kRemovalPowers[r % std::size(kRemovalPowers)];
      switch (r / static_cast<int>(std::size(kRemovalPowers))) {
        case 0:
          search.RemoveDistance(count, removal_power, rng, removed);
          break;
        case 1:
          search.RemoveWorst(count, removal_power, rng, removed);
          break;
        default:
          search.RemoveSegment(count, rng, removed);
          break;
      }
      search.SetNoise(noisy ? kNoise : 0.0, rng.Next());
      search.Insert(removed, kInsertionPowers[ins], rng);
      search.SetNoise(0.0, 0);
      focus.clear();
      for (int c : removed) {
        for (int v : instance.cluster(c)) {
          if (search.InTour(v)) focus.push_back(v);
        }
      }
      search.LocalSearch(focus, 1, rng);
      double candidate = search.Cost();

      if (candidate < result.cost - 1e-9 * std::abs(result.cost)) {
        // A new best: polish it fully before keeping it.
        search.LocalSearch({}, 5, rng);
        candidate = search.Cost();
        result.tour = search.tour();
        result.cost = candidate;
        result.found_at_s = std::chrono::duration<double>(Clock::now() - shared.start).count();
        shared.Improved(candidate);
        since_improvement = 0;
      } else {
        ++since_improvement;
      }
      const double score =
          current_cost > 0 ? 100.0 * std::max(current_cost - candidate, 0.0) / current_cost : 0.0;
      if (rng.Uniform() < random_accept ||
          candidate < current_cost - temperature * std::log(std::max(rng.Uniform(), 1e-300))) {
        current = search.tour();
        current_cost = candidate;
      }
      removal.Score(r, score);
      insertion.Score(ins, score);
      noise.Score(noisy, score);
      if (it % 100 == 99) {
        removal.Update();
        insertion.Update();
        noise.Update();
      }
    }
  }
  return result;
}

std::vector<int> RotateToCluster(const GtspInstance& instance, std::vector<int> tour, int cluster) {
  for (size_t i = 0; i < tour.size(); ++i) {
    if (instance.cluster_of(tour[i]) == cluster) {
      std::rotate(tour.begin(), tour.begin() + static_cast<long>(i), tour.end());
      break;
    }
  }
  return tour;
}

// InvalidArgument when `options` do not fit `instance`.
absl::Status ValidateOptions(const GtspInstance& instance, const GtspOptions& options) {
  if (options.start_cluster >= instance.num_clusters()) {
    return absl::InvalidArgumentError(absl::StrCat("gtsp.start_cluster: ", options.start_cluster,
                                                   " is not a cluster (there are ",
                                                   instance.num_clusters(), ")"));
  }
  if (std::isnan(options.time_limit_s) || options.time_limit_s < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("gtsp.time_limit_s: must be >= 0, got ", options.time_limit_s));
  }
  if (options.max_iterations < 0 || options.num_threads < 0 || options.cold_trials < 0) {
    return absl::InvalidArgumentError(
        "gtsp: max_iterations, num_threads and cold_trials must be >= 0");
  }
  if (options.cold_trials > kMaxColdTrials) {
    return absl::InvalidArgumentError(
        absl::StrCat("gtsp.cold_trials: at most ", kMaxColdTrials, ", got ", options.cold_trials));
  }
  return absl::OkStatus();
}

// SolveGtsp on `instance` as `cost` views it (valid options).
absl::StatusOr<GtspTour> SolveOnView(const GtspInstance& instance, const CostView& cost,
                                     const GtspOptions& options, const Termination& stop,
                                     const common::ProgressSink& progress) {
  const auto start = Clock::now();
  const Termination budget = Termination::After(options.time_limit_s);
  const Termination any = Termination::Any(stop, budget);

  GtspTour out;
  const int m = instance.num_clusters();
  if (m <= 3) {
    auto exact = SolveGtspExact(instance);
    if (!exact.ok()) return exact.status();
    out = *std::move(exact);
    out.stats.trials = 0;
  } else {
    Effort effort = EffortOf(options.mode, m);
    if (options.cold_trials > 0) effort.cold_trials = options.cold_trials;
    Shared shared;
    shared.options = &options;
    shared.progress = &progress;
    shared.start = start;
    shared.iteration_budget = static_cast<long>(effort.cold_trials) * effort.warm_restarts *
                              effort.iterations_per_cluster * m;
    const long cap = options.max_iterations > 0
                         ? std::max<long>(1, options.max_iterations / effort.cold_trials)
                         : 0;
    if (cap > 0)
      shared.iteration_budget = std::min(shared.iteration_budget, options.max_iterations);

    std::vector<TrialResult> results(effort.cold_trials);
    common::ParallelFor(effort.cold_trials, options.num_threads, [&](int t, int /*worker*/) {
      if (any.ShouldStop() && t > 0) return;
      results[t] = RunTrial(instance, cost, t, effort, cap, shared, any);
    });

    // The best trial, ties to the lowest index: independent of thread scheduling.
    int best = -1;
    for (int t = 0; t < effort.cold_trials; ++t) {
      out.stats.iterations += results[t].iterations;
      if (results[t].tour.empty()) continue;
      ++out.stats.trials;
      if (best < 0 || results[t].cost < results[best].cost) best = t;
    }
    out.vertices = results[best].tour;
    out.stats.time_to_best_s = results[best].found_at_s;
  }

  out.cost = instance.TourCost(out.vertices);
  out.stats.time_s = std::chrono::duration<double>(Clock::now() - start).count();
  out.stats.memory_bytes = instance.memory_bytes() + cost.memory_bytes();
  out.stats.stop_reason = stop.Check() == StopReason::kCancelled ? StopReason::kCancelled
                          : budget.ShouldStop()                  ? StopReason::kBudget
                                                                 : StopReason::kNone;
  if (options.start_cluster >= 0) {
    out.vertices = RotateToCluster(instance, std::move(out.vertices), options.start_cluster);
  }
  if (!std::isfinite(out.cost)) {
    return absl::NotFoundError(absl::StrCat(
        "gtsp: no tour of finite cost found (the best tour found misses edges); the cluster ",
        "graph may be disconnected"));
  }
  common::ProgressEvent done;
  done.stage = "gtsp";
  done.done = done.total = 1.0;
  done.best_cost = out.cost;
  common::Report(progress, done);
  return out;
}

}  // namespace

absl::StatusOr<GtspTour> SolveGtsp(const GtspInstance& instance, const GtspOptions& options,
                                   const Termination& stop, const common::ProgressSink& progress) {
  if (absl::Status valid = ValidateOptions(instance, options); !valid.ok()) return valid;
  const CostView cost(instance, stop);
  if (!cost.complete()) return common::StopStatus(stop, "gtsp");
  return SolveOnView(instance, cost, options, stop, progress);
}

// The instance and the search's view of it, together at a fixed address: the view reads the
// instance.
struct GtspSolver::Parts {
  Parts(GtspInstance i, const Termination& stop) : instance(std::move(i)) {
    cost.emplace(instance, stop);
  }
  GtspInstance instance;
  std::optional<CostView> cost;  // Rebuilt in place when it cannot be mended.
};

GtspSolver::GtspSolver(GtspInstance instance)
    : parts_(std::make_unique<Parts>(std::move(instance), Termination())) {}

GtspSolver::GtspSolver(std::unique_ptr<Parts> parts) : parts_(std::move(parts)) {}

absl::StatusOr<GtspSolver> GtspSolver::Create(GtspInstance instance, const Termination& stop) {
  auto parts = std::make_unique<Parts>(std::move(instance), stop);
  if (!parts->cost->complete()) return common::StopStatus(stop, "gtsp");
  return GtspSolver(std::move(parts));
}
GtspSolver::GtspSolver(GtspSolver&&) noexcept = default;
GtspSolver& GtspSolver::operator=(GtspSolver&&) noexcept = default;
GtspSolver::~GtspSolver() = default;

const GtspInstance& GtspSolver::instance() const { return parts_->instance; }

absl::Status GtspSolver::SetSymmetricCosts(const std::vector<GtspEdge>& edges) {
  if (absl::Status set = parts_->instance.SetSymmetricCosts(edges); !set.ok()) return set;
  if (parts_->cost->CanMend()) {
    parts_->cost->Mend(edges);
  } else {
    parts_->cost.emplace(parts_->instance, Termination());
  }
  return absl::OkStatus();
}

absl::StatusOr<GtspTour> GtspSolver::Solve(const GtspOptions& options, const Termination& stop,
                                           const common::ProgressSink& progress) const {
  if (absl::Status valid = ValidateOptions(parts_->instance, options); !valid.ok()) return valid;
  return SolveOnView(parts_->instance, *parts_->cost, options, stop, progress);
}

size_t GtspSolver::memory_bytes() const {
  return parts_->instance.memory_bytes() + parts_->cost->memory_bytes();
}

}  // namespace taskseq::gtsp
