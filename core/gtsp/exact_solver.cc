#include "core/gtsp/exact_solver.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace taskseq::gtsp {

absl::StatusOr<GtspTour> SolveGtspExact(const GtspInstance& instance) {
  const int m = instance.num_clusters();
  if (m > kMaxExactClusters) {
    return absl::InvalidArgumentError(
        absl::StrCat("gtsp: exact solver takes at most ", kMaxExactClusters, " clusters, got ", m));
  }
  GtspTour best;
  best.cost = kNoEdge;
  if (m == 1) {
    best.vertices = {instance.cluster(0)[0]};
    best.cost = 0.0;
    return best;
  }
  // Start in the smallest cluster; the others are the DP's subset bits.
  int start = 0;
  for (int c = 1; c < m; ++c) {
    if (instance.cluster(c).size() < instance.cluster(start).size()) start = c;
  }
  std::vector<int> others;
  for (int c = 0; c < m; ++c) {
    if (c != start) others.push_back(c);
  }
  const int k = m - 1;
  const int n = instance.num_vertices();
  const size_t subsets = size_t{1} << k;
  // cost[mask * n + v]: cheapest path from s through exactly the clusters in mask, ending
  // at v (whose cluster is in mask).
  std::vector<double> cost(subsets * n);
  std::vector<int> parent(subsets * n);
  for (int s : instance.cluster(start)) {
    std::fill(cost.begin(), cost.end(), kNoEdge);
    for (int b = 0; b < k; ++b) {
      for (int v : instance.cluster(others[b])) {
        cost[(size_t{1} << b) * n + v] = instance.Cost(s, v);
        parent[(size_t{1} << b) * n + v] = s;
      }
    }
    for (size_t mask = 1; mask < subsets; ++mask) {
      for (int b = 0; b < k; ++b) {
        if (!(mask & (size_t{1} << b))) continue;
        for (int v : instance.cluster(others[b])) {
          const double base = cost[mask * n + v];
          if (!std::isfinite(base)) continue;
          for (int b2 = 0; b2 < k; ++b2) {
            if (mask & (size_t{1} << b2)) continue;
            const size_t next = mask | (size_t{1} << b2);
            for (int w : instance.cluster(others[b2])) {
              const double c = base + instance.Cost(v, w);
              if (c < cost[next * n + w]) {
                cost[next * n + w] = c;
                parent[next * n + w] = v;
              }
            }
          }
        }
      }
    }
    const size_t full = subsets - 1;
    for (int b = 0; b < k; ++b) {
      for (int v : instance.cluster(others[b])) {
        const double c = cost[full * n + v] + instance.Cost(v, s);
        if (c < best.cost) {
          best.cost = c;
          best.vertices.assign(1, s);
          // Walk the parents back from v.
          std::vector<int> path;
          size_t mask = full;
          int at = v;
          while (at != s) {
            path.push_back(at);
            const int prev = parent[mask * n + at];
            mask &=
                ~(size_t{1} << std::distance(others.begin(), std::find(others.begin(), others.end(),
                                                                       instance.cluster_of(at))));
            at = prev;
          }
          best.vertices.insert(best.vertices.end(), path.rbegin(), path.rend());
        }
      }
    }
  }
  if (!std::isfinite(best.cost)) {
    return absl::NotFoundError("gtsp: no tour of finite cost exists");
  }
  return best;
}

}  // namespace taskseq::gtsp
