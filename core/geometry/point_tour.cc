#include "core/geometry/point_tour.h"

#include <algorithm>
#include <limits>
#include <memory>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"
#include "core/common/point_index.h"
#include "core/common/random.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"

namespace taskseq::geometry {

namespace {

// Moves must gain more than this [m]: ties and rounding never cycle the search.
constexpr double kMinGain = 1e-10;
// Kicks swap two adjacent segments of up to this many points.
constexpr int kMaxKickSegment = 50;

// A tour as an array with each point's position, changed by 2-opt reversals, Or-opt segment
// moves and double-bridge kicks, every write journalled so a kick that does not pay can be
// undone in the time it took.
class TourSearch {
 public:
  TourSearch(const std::vector<Eigen::Vector3d>& points, std::vector<std::vector<int>> neighbours,
             std::vector<int> order)
      : points_(points),
        neighbours_(std::move(neighbours)),
        tour_(std::move(order)),
        pos_(tour_.size()),
        queued_(tour_.size(), 0) {
    for (int i = 0; i < size(); ++i) pos_[tour_[i]] = i;
    length_ = ClosedTourLength(points_, tour_);
  }

  int size() const { return static_cast<int>(tour_.size()); }
  const std::vector<int>& tour() const { return tour_; }

  // 2-opt and Or-opt from every point until none gains.
  void Optimise() {
    for (int city : tour_) Enqueue(city);
    Drain();
  }

  // Swaps two adjacent segments at a random place (a double bridge, which 2-opt and Or-opt
  // moves do not undo), re-optimises around it, and keeps the result only if shorter.
  void Kick(common::Rng& rng) {
    const int m = size();
    const int longest = std::min(kMaxKickSegment, (m - 2) / 2);
    if (longest < 1) return;
    const double before = length_;
    journal_.clear();
    journalling_ = true;
    const int i = static_cast<int>(rng.Below(m));
    const int len_a = 1 + static_cast<int>(rng.Below(longest));
    const int len_b = 1 + static_cast<int>(rng.Below(longest));
    const int a0 = At(i + 1);
    const int a1 = At(i + len_a);
    const int b0 = At(i + len_a + 1);
    const int b1 = At(i + len_a + len_b);
    const int prev = At(i);
    const int next = At(i + len_a + len_b + 1);
    length_ += Dist(prev, b0) + Dist(b1, a0) + Dist(a1, next) - Dist(prev, a0) - Dist(a1, b0) -
               Dist(b1, next);
    std::vector<int> moved;
    for (int k = 1; k <= len_a + len_b; ++k) moved.push_back(At(i + k));
    std::rotate(moved.begin(), moved.begin() + len_a, moved.end());
    for (int k = 0; k < len_a + len_b; ++k) Set((i + 1 + k) % m, moved[k]);
    for (int city : {prev, a0, a1, b0, b1, next}) Enqueue(city);
    Drain();
    journalling_ = false;
    if (length_ < before - kMinGain) return;
    for (auto it = journal_.rbegin(); it != journal_.rend(); ++it) tour_[it->first] = it->second;
    for (const auto& entry : journal_) pos_[tour_[entry.first]] = entry.first;
    length_ = before;
  }

 private:
  double Dist(int a, int b) const { return (points_[a] - points_[b]).norm(); }
  int At(long position) const { return tour_[((position % size()) + size()) % size()]; }
  int Next(int city) const { return At(pos_[city] + 1); }
  int Prev(int city) const { return At(pos_[city] - 1); }

  void Set(int position, int city) {
    if (journalling_) journal_.emplace_back(position, tour_[position]);
    tour_[position] = city;
    pos_[city] = position;
  }

  void Enqueue(int city) {
    if (queued_[city]) return;
    queued_[city] = 1;
    queue_.push_back(city);
  }

  void Drain() {
    for (size_t q = 0; q < queue_.size(); ++q) {
      const int city = queue_[q];
      queued_[city] = 0;
      if (TryTwoOpt(city, true) || TryTwoOpt(city, false) || TryOrOpt(city)) Enqueue(city);
    }
    queue_.clear();
  }

  // Reverses the tour from position i forward to position j (inclusive), or, when shorter,
  // the rest of the tour: the same cycle either way.
  void Reverse(int i, int j) {
    const int m = size();
    int len = ((j - i) % m + m) % m + 1;
    if (2 * len > m) {
      const int from = (j + 1) % m;
      j = (i - 1 + m) % m;
      i = from;
      len = m - len;
    }
    for (int k = 0; k < len / 2; ++k) {
      const int a = (i + k) % m;
      const int b = ((j - k) % m + m) % m;
      const int city_a = tour_[a];
      Set(a, tour_[b]);
      Set(b, city_a);
    }
  }

  // Replaces edges (a, b) and (c, d), b and d a's and c's successors (or predecessors), by
  // (a, c) and (b, d), for the first neighbour c of a that gains.
  bool TryTwoOpt(int a, bool forward) {
    const int b = forward ? Next(a) : Prev(a);
    const double ab = Dist(a, b);
    for (int c : neighbours_[a]) {
      const double ac = Dist(a, c);
      if (ac >= ab - kMinGain) break;
      const int d = forward ? Next(c) : Prev(c);
      if (c == b || d == a) continue;
      const double gain = ab + Dist(c, d) - ac - Dist(b, d);
      if (gain <= kMinGain) continue;
      if (forward) {
        Reverse(pos_[b], pos_[c]);
      } else {
        Reverse(pos_[a], pos_[d]);
      }
      length_ -= gain;
      for (int city : {b, c, d}) Enqueue(city);
      return true;
    }
    return false;
  }

  // Moves the segment of 1-3 points that starts at s1 (forward) between two neighbouring
  // points elsewhere, either way round, for the first placement that gains.
  bool TryOrOpt(int s1) {
    const int m = size();
    int s2 = s1;
    for (int len = 1; len <= 3 && len + 3 <= m; ++len, s2 = Next(s2)) {
      const int p = Prev(s1);
      const int n = Next(s2);
      const double removed = Dist(p, s1) + Dist(s2, n) - Dist(p, n);
      if (removed <= kMinGain) continue;
      const auto in_segment = [&](int city) { return ((pos_[city] - pos_[s1]) % m + m) % m < len; };
      for (const int end : {s1, s2}) {
        const int other = end == s1 ? s2 : s1;
        for (int c : neighbours_[end]) {
          const double added_c = Dist(c, end);
          if (added_c >= removed - kMinGain) break;
          if (in_segment(c)) continue;
          for (const int e : {Next(c), Prev(c)}) {
            if (in_segment(e)) continue;
            const double gain = removed - (added_c + Dist(other, e) - Dist(c, e));
            if (gain <= kMinGain) continue;
            MoveSegment(s1, len, c, e, end);
            length_ -= gain;
            for (int city : {p, n, s1, s2, c, e}) Enqueue(city);
            return true;
          }
        }
      }
    }
    return false;
  }

  // Moves the `len` points from s1 forward to between the adjacent points c and e, with
  // `end` (s1 or the segment's last point) beside c. Shifts whichever side is shorter.
  void MoveSegment(int s1, int len, int c, int e, int end) {
    const int m = size();
    std::vector<int> segment;
    for (int k = 0; k < len; ++k) segment.push_back(At(pos_[s1] + k));
    // The inserted points in forward order between u and w = Next(u).
    const bool after_c = e == Next(c);
    const int u = after_c ? c : e;
    const bool end_first = (end == s1) == after_c;
    if (!end_first) std::reverse(segment.begin(), segment.end());
    const int seg_begin = pos_[s1];
    const int seg_end = (seg_begin + len - 1) % m;
    const int ahead = ((pos_[u] - seg_end) % m + m) % m;  // points from Next(s2) to u
    const int behind = m - len - ahead;                   // points from Next(u) to Prev(s1)
    if (ahead <= behind) {
      // Shift the points after the segment, up to u, back by len; the segment follows them.
      for (int k = 0; k < ahead; ++k) Set((seg_begin + k) % m, At(seg_end + 1 + k));
      for (int k = 0; k < len; ++k) Set((seg_begin + ahead + k) % m, segment[k]);
    } else {
      // Shift the points from w to Prev(s1) forward by len; the segment precedes them.
      for (int k = 0; k < behind; ++k) Set((seg_end - k + m) % m, At(seg_begin - 1 - k));
      const int first = ((seg_end - behind - len + 1) % m + m) % m;
      for (int k = 0; k < len; ++k) Set((first + k) % m, segment[k]);
    }
  }

  const std::vector<Eigen::Vector3d>& points_;
  const std::vector<std::vector<int>> neighbours_;
  std::vector<int> tour_;
  std::vector<int> pos_;
  std::vector<char> queued_;
  std::vector<int> queue_;
  std::vector<std::pair<int, int>> journal_;  // (position, the point it held)
  bool journalling_ = false;
  double length_ = 0.0;
};

// A k-d tree over the points `ids` names; its indices are positions in `ids`.
common::PointIndex IndexOf(const std::vector<Eigen::Vector3d>& points,
                           const std::vector<int>& ids) {
  Eigen::MatrixXd columns(3, ids.size());
  for (size_t i = 0; i < ids.size(); ++i) columns.col(i) = points[ids[i]];
  return common::PointIndex(columns);
}

// Each point's nearest other points, nearest first.
std::vector<std::vector<int>> NeighbourLists(const std::vector<Eigen::Vector3d>& points,
                                             const common::PointIndex& index, int k) {
  std::vector<std::vector<int>> lists(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    for (const common::PointNeighbour& n : index.Nearest(points[i], k + 1)) {
      if (n.index != static_cast<int>(i)) lists[i].push_back(n.index);
    }
    if (static_cast<int>(lists[i].size()) > k) lists[i].resize(k);
  }
  return lists;
}

// Nearest neighbour from point 0: the nearest unvisited point, looked for among the point's
// neighbours, then in a k-d tree of the unvisited points, rebuilt when half of those it holds
// have been visited (so near-duplicate points, which fill each other's lists, cost no scans).
std::vector<int> NearestNeighbourTour(const std::vector<Eigen::Vector3d>& points,
                                      const std::vector<std::vector<int>>& neighbours) {
  const int m = static_cast<int>(points.size());
  std::vector<char> visited(m, 0);
  std::vector<int> order{0};
  visited[0] = 1;
  std::unique_ptr<common::PointIndex> rest;
  std::vector<int> rest_points;  // what rest's indices stand for
  int rest_visited = 0;
  for (int step = 1; step < m; ++step) {
    const int at = order.back();
    int best = -1;
    for (int c : neighbours[at]) {
      if (!visited[c]) {
        best = c;
        break;
      }
    }
    if (best < 0 && (!rest || 2 * rest_visited > static_cast<int>(rest_points.size()))) {
      rest_points.clear();
      for (int c = 0; c < m; ++c) {
        if (!visited[c]) rest_points.push_back(c);
      }
      rest = std::make_unique<common::PointIndex>(IndexOf(points, rest_points));
      rest_visited = 0;
    }
    const int rest_size = static_cast<int>(rest_points.size());
    for (int k = 16; best < 0; k *= 4) {
      for (const common::PointNeighbour& n : rest->Nearest(points[at], std::min(k, rest_size))) {
        if (!visited[rest_points[n.index]]) {
          best = rest_points[n.index];
          break;
        }
      }
      if (k >= rest_size) break;
    }
    TASKSEQ_DEMAND(best >= 0);  // every unvisited point is in rest
    visited[best] = 1;
    if (rest && std::binary_search(rest_points.begin(), rest_points.end(), best)) ++rest_visited;
    order.push_back(best);
  }
  return order;
}

}  // namespace

absl::StatusOr<std::vector<int>> SolvePointTour(const std::vector<Eigen::Vector3d>& points,
                                                int start, const PointTourOptions& options,
                                                const common::Termination& stop) {
  const int m = static_cast<int>(points.size());
  if (start >= m) {
    return absl::InvalidArgumentError(
        absl::StrCat("point tour: start ", start, " is not one of the ", m, " points"));
  }
  if (m <= 3) {
    std::vector<int> order(m);
    for (int i = 0; i < m; ++i) order[i] = (std::max(start, 0) + i) % m;
    return order;
  }
  std::vector<int> all(m);
  std::iota(all.begin(), all.end(), 0);
  const common::PointIndex index = IndexOf(points, all);
  std::vector<std::vector<int>> neighbours =
      NeighbourLists(points, index, std::clamp(options.neighbours, 1, m - 1));
  std::vector<int> greedy = NearestNeighbourTour(points, neighbours);
  TourSearch search(points, std::move(neighbours), std::move(greedy));
  search.Optimise();
  common::Rng rng(common::DeriveSeed(options.seed, 0x7075));
  const long kicks = std::min(options.max_kicks,
                              static_cast<long>(options.kicks_per_point) * static_cast<long>(m));
  for (long k = 0; k < kicks; ++k) {
    if ((k & 255) == 0 && stop.ShouldStop()) break;
    search.Kick(rng);
  }
  TASKSEQ_RETURN_IF_ERROR(common::StopStatus(stop, "point tour"));
  std::vector<int> order = search.tour();
  const auto first = std::find(order.begin(), order.end(), std::max(start, 0));
  std::rotate(order.begin(), first, order.end());
  return order;
}

double ClosedTourLength(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& order) {
  double length = 0.0;
  for (size_t i = 0; i < order.size(); ++i) {
    length += (points[order[i]] - points[order[(i + 1) % order.size()]]).norm();
  }
  return length;
}

}  // namespace taskseq::geometry
