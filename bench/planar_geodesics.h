#pragma once

// Ground truth for the planar scenario: exact-as-we-can geodesics in its 2-D C-space.
// The C-space box is rasterised (cell centres, exact segment-versus-box checker); a
// 16-connected Dijkstra runs from each configuration's cell; each path is then shortened
// on the grid (greedy doubling shortcuts), removing most of the 16-connected metric's
// bias (up to 1.3 %). Cached in the build folder, since it takes a while.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <queue>
#include <string>
#include <vector>

#include "bench/planar_scenario.h"

namespace taskseq::bench {

class CspaceGrid {
 public:
  CspaceGrid(const PlanarScenario& s, double limit, int resolution)
      : limit_(limit), n_(resolution), cell_(2 * limit / resolution), free_(n_ * n_) {
    const collision::PlanarSegmentWorld exact(s.link_lengths, s.boxes);
    Eigen::VectorXd q(2);
    for (int i = 0; i < n_; ++i) {
      for (int k = 0; k < n_; ++k) {
        q << Centre(i), Centre(k);
        free_[Index(i, k)] = exact.IsFree(q);
      }
    }
    BuildMoves();
  }
  int n() const { return n_; }
  double cell() const { return cell_; }
  double Centre(int i) const { return -limit_ + (i + 0.5) * cell_; }
  int Cell(double x) const { return std::clamp(static_cast<int>((x + limit_) / cell_), 0, n_ - 1); }
  int Index(int i, int k) const { return i * n_ + k; }
  bool Free(int i, int k) const {
    return i >= 0 && k >= 0 && i < n_ && k < n_ && free_[Index(i, k)];
  }
  bool FreeAt(double x, double y) const { return Free(Cell(x), Cell(y)); }

  // Every sample along the segment (quarter-cell steps) lies in a free cell.
  bool SegmentFree(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.25 * cell_))));
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / steps);
      if (!FreeAt(p.x(), p.y())) return false;
    }
    return true;
  }

  // 16-connected Dijkstra from cell `source`: fills dist and parent. A move is allowed
  // when the straight segment between the two cell centres stays in free cells.
  void Dijkstra(int source, std::vector<double>& dist, std::vector<int>& parent) const {
    dist.assign(n_ * n_, INFINITY);
    parent.assign(n_ * n_, -1);
    using Entry = std::pair<double, int>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
    dist[source] = 0.0;
    heap.push({0.0, source});
    while (!heap.empty()) {
      const auto [d, u] = heap.top();
      heap.pop();
      if (d > dist[u]) continue;
      const int i = u / n_;
      const int k = u % n_;
      for (int m = 0; m < 16; ++m) {
        if (!(moves_[u] & (1u << m))) continue;
        const int v = Index(i + kMoves[m][0], k + kMoves[m][1]);
        const double nd = d + cell_ * kMoveLength[m];
        if (nd < dist[v]) {
          dist[v] = nd;
          parent[v] = u;
          heap.push({nd, v});
        }
      }
    }
  }

  void BuildMoves() {
    moves_.assign(n_ * n_, 0);
    for (int i = 0; i < n_; ++i) {
      for (int k = 0; k < n_; ++k) {
        if (!Free(i, k)) continue;
        for (int m = 0; m < 16; ++m) {
          const int i2 = i + kMoves[m][0];
          const int k2 = k + kMoves[m][1];
          if (!Free(i2, k2)) continue;
          if (SegmentFree({Centre(i), Centre(k)}, {Centre(i2), Centre(k2)})) {
            moves_[Index(i, k)] |= static_cast<uint16_t>(1u << m);
          }
        }
      }
    }
  }

 private:
  static constexpr int kMoves[16][2] = {{1, 0},  {-1, 0},  {0, 1},  {0, -1}, {1, 1},  {1, -1},
                                        {-1, 1}, {-1, -1}, {2, 1},  {2, -1}, {-2, 1}, {-2, -1},
                                        {1, 2},  {1, -2},  {-1, 2}, {-1, -2}};
  static constexpr double kMoveLength[16] = {1,
                                             1,
                                             1,
                                             1,
                                             M_SQRT2,
                                             M_SQRT2,
                                             M_SQRT2,
                                             M_SQRT2,
                                             2.23606797749979,
                                             2.23606797749979,
                                             2.23606797749979,
                                             2.23606797749979,
                                             2.23606797749979,
                                             2.23606797749979,
                                             2.23606797749979,
                                             2.23606797749979};
  std::vector<uint16_t> moves_;
  double limit_;
  int n_;
  double cell_;
  std::vector<char> free_;
};

// Geodesic lengths for s.cross_pairs (inf where none), cached in `cache_path`.
inline std::vector<double> PlanarGeodesics(const PlanarScenario& s, double limit, int resolution,
                                           const std::string& cache_path) {
  std::vector<double> out(s.cross_pairs.size(), INFINITY);
  {
    std::ifstream cache(cache_path, std::ios::binary);
    if (cache.read(reinterpret_cast<char*>(out.data()), out.size() * sizeof(double)) &&
        cache.peek() == EOF) {
      return out;
    }
  }
  std::fprintf(stderr, "computing ground-truth geodesics on a %d^2 grid (cached in %s)...\n",
               resolution, cache_path.c_str());
  const CspaceGrid grid(s, limit, resolution);
  std::vector<double> dist;
  std::vector<int> parent;
  std::vector<Eigen::Vector2d> cells;
  for (int a = 0; a < static_cast<int>(s.configs.size()); ++a) {
    bool any = false;
    for (const auto& p : s.cross_pairs) any |= p.first == a;
    if (!any) continue;
    const Eigen::VectorXd& qa = s.configs[a];
    grid.Dijkstra(grid.Index(grid.Cell(qa[0]), grid.Cell(qa[1])), dist, parent);
    for (size_t p = 0; p < s.cross_pairs.size(); ++p) {
      if (s.cross_pairs[p].first != a) continue;
      const Eigen::VectorXd& qb = s.configs[s.cross_pairs[p].second];
      const int target = grid.Index(grid.Cell(qb[0]), grid.Cell(qb[1]));
      if (!std::isfinite(dist[target])) continue;
      // The cell path, with the exact end configurations at both ends.
      cells.assign(1, Eigen::Vector2d(qb[0], qb[1]));
      for (int u = parent[target]; u >= 0 && parent[u] >= 0; u = parent[u]) {
        cells.emplace_back(grid.Centre(u / grid.n()), grid.Centre(u % grid.n()));
      }
      cells.emplace_back(qa[0], qa[1]);
      // Greedy doubling shortcuts: from each anchor, the farthest visible point found by
      // doubling the stride, then bisecting.
      double length = 0.0;
      size_t i = 0;
      while (i + 1 < cells.size()) {
        size_t good = i + 1;
        size_t stride = 2;
        size_t bad = cells.size();
        while (i + stride < cells.size() && grid.SegmentFree(cells[i], cells[i + stride])) {
          good = i + stride;
          stride *= 2;
        }
        bad = std::min(cells.size(), i + stride);
        while (bad - good > 1) {
          const size_t mid = (good + bad) / 2;
          if (grid.SegmentFree(cells[i], cells[mid])) {
            good = mid;
          } else {
            bad = mid;
          }
        }
        length += (cells[good] - cells[i]).norm();
        i = good;
      }
      out[p] = length;
    }
  }
  std::ofstream cache(cache_path, std::ios::binary);
  cache.write(reinterpret_cast<const char*>(out.data()), out.size() * sizeof(double));
  return out;
}

}  // namespace taskseq::bench
