#include "core/gtsp/instance.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/common/stop_status.h"

namespace taskseq::gtsp {

namespace {

constexpr int kCallbackCacheLimit = 2048;

// InvalidArgument naming edges[i] when it leaves 0..n-1 or its cost is NaN or negative.
absl::Status ValidateEdge(size_t i, const GtspEdge& e, int n) {
  if (e.from < 0 || e.from >= n || e.to < 0 || e.to >= n) {
    return absl::InvalidArgumentError(
        absl::StrCat("gtsp: edges[", i, "] joins ", e.from, " and ", e.to, ", outside 0..", n - 1));
  }
  if (std::isnan(e.cost) || e.cost < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("gtsp: edges[", i, "] costs ", e.cost, ", must be >= 0 or +inf"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status GtspInstance::ValidateClusters(const std::vector<std::vector<int>>& clusters,
                                            int num_vertices, std::vector<int>& cluster_of) {
  if (num_vertices <= 0) return absl::InvalidArgumentError("gtsp: the instance has no vertices");
  if (clusters.empty()) return absl::InvalidArgumentError("gtsp: the instance has no clusters");
  cluster_of.assign(num_vertices, -1);
  for (size_t c = 0; c < clusters.size(); ++c) {
    if (clusters[c].empty()) {
      return absl::InvalidArgumentError(absl::StrCat("gtsp: cluster ", c, " is empty"));
    }
    for (int v : clusters[c]) {
      if (v < 0 || v >= num_vertices) {
        return absl::InvalidArgumentError(absl::StrCat("gtsp: cluster ", c, " names vertex ", v,
                                                       ", outside 0..", num_vertices - 1));
      }
      if (cluster_of[v] != -1) {
        return absl::InvalidArgumentError(
            absl::StrCat("gtsp: vertex ", v, " is in clusters ", cluster_of[v], " and ", c));
      }
      cluster_of[v] = static_cast<int>(c);
    }
  }
  for (int v = 0; v < num_vertices; ++v) {
    if (cluster_of[v] == -1) {
      return absl::InvalidArgumentError(absl::StrCat("gtsp: vertex ", v, " is in no cluster"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<GtspInstance> GtspInstance::FromMatrix(std::vector<std::vector<int>> clusters,
                                                      CostMatrix costs,
                                                      const common::Termination& stop) {
  const auto n = static_cast<int>(std::llround(std::sqrt(static_cast<double>(costs.size()))));
  if (static_cast<size_t>(n) * n != costs.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("gtsp: cost matrix has ", costs.size(), " entries, not a square"));
  }
  GtspInstance inst;
  if (absl::Status s = ValidateClusters(clusters, n, inst.cluster_of_); !s.ok()) return s;
  bool symmetric = true;
  for (int u = 0; u < n; ++u) {
    if (stop.ShouldStop()) return common::StopStatus(stop, "gtsp");
    costs[static_cast<size_t>(u) * n + u] = 0.0;
    for (int v = 0; v < n; ++v) {
      const double c = costs[static_cast<size_t>(u) * n + v];
      if (std::isnan(c) || c < 0.0) {
        return absl::InvalidArgumentError(
            absl::StrCat("gtsp: cost ", u, " -> ", v, " is ", c, ", must be >= 0 or +inf"));
      }
      if (std::isfinite(c)) inst.max_finite_cost_ = std::max(inst.max_finite_cost_, c);
      if (v > u && c != costs[static_cast<size_t>(v) * n + u]) symmetric = false;
    }
  }
  inst.num_vertices_ = n;
  inst.clusters_ = std::move(clusters);
  for (auto& cl : inst.clusters_) std::sort(cl.begin(), cl.end());
  inst.storage_ = CostStorage::kDense;
  inst.symmetric_ = symmetric;
  inst.dense_ = std::move(costs);
  return inst;
}

absl::StatusOr<GtspInstance> GtspInstance::FromEdges(std::vector<std::vector<int>> clusters,
                                                     const std::vector<GtspEdge>& edges,
                                                     bool symmetric) {
  int n = 0;
  for (const auto& cl : clusters) {
    for (int v : cl) n = std::max(n, v + 1);
  }
  GtspInstance inst;
  if (absl::Status s = ValidateClusters(clusters, n, inst.cluster_of_); !s.ok()) return s;
  std::vector<GtspEdge> all;
  all.reserve(edges.size() * (symmetric ? 2 : 1));
  for (size_t i = 0; i < edges.size(); ++i) {
    const GtspEdge& e = edges[i];
    if (absl::Status s = ValidateEdge(i, e, n); !s.ok()) return s;
    if (!std::isfinite(e.cost) || e.from == e.to) continue;
    all.push_back(e);
    if (symmetric) all.push_back({e.to, e.from, e.cost});
  }
  // Rows grouped by the target's cluster, ascending within it: each row's edges into one
  // cluster are one run, found through the row's cluster directory.
  const std::vector<int>& cluster_of = inst.cluster_of_;
  std::sort(all.begin(), all.end(), [&](const GtspEdge& a, const GtspEdge& b) {
    if (a.from != b.from) return a.from < b.from;
    if (cluster_of[a.to] != cluster_of[b.to]) return cluster_of[a.to] < cluster_of[b.to];
    return a.to != b.to ? a.to < b.to : a.cost < b.cost;
  });
  inst.row_start_.assign(n + 1, 0);
  for (size_t i = 0; i < all.size(); ++i) {
    if (i > 0 && all[i].from == all[i - 1].from && all[i].to == all[i - 1].to) continue;
    inst.col_.push_back(all[i].to);
    inst.val_.push_back(all[i].cost);
    inst.row_start_[all[i].from + 1]++;
    inst.max_finite_cost_ = std::max(inst.max_finite_cost_, all[i].cost);
  }
  for (int u = 0; u < n; ++u) inst.row_start_[u + 1] += inst.row_start_[u];
  inst.num_vertices_ = n;
  inst.clusters_ = std::move(clusters);
  for (auto& cl : inst.clusters_) std::sort(cl.begin(), cl.end());
  inst.storage_ = CostStorage::kSparse;
  inst.BuildClusterDirectory();
  inst.symmetric_ = true;
  for (int u = 0; u < n && inst.symmetric_; ++u) {
    for (size_t k = inst.row_start_[u]; k < inst.row_start_[u + 1]; ++k) {
      if (inst.SparseCost(inst.col_[k], u) != inst.val_[k]) {
        inst.symmetric_ = false;
        break;
      }
    }
  }
  return inst;
}

absl::StatusOr<GtspInstance> GtspInstance::FromCallback(std::vector<std::vector<int>> clusters,
                                                        int num_vertices,
                                                        std::function<double(int, int)> cost) {
  if (!cost) return absl::InvalidArgumentError("gtsp: the cost callback is empty");
  if (num_vertices > 0 && num_vertices <= kCallbackCacheLimit) {
    CostMatrix dense(static_cast<size_t>(num_vertices) * num_vertices);
    for (int u = 0; u < num_vertices; ++u) {
      for (int v = 0; v < num_vertices; ++v) {
        dense[static_cast<size_t>(u) * num_vertices + v] = u == v ? 0.0 : cost(u, v);
      }
    }
    return FromMatrix(std::move(clusters), std::move(dense));
  }
  GtspInstance inst;
  if (absl::Status s = ValidateClusters(clusters, num_vertices, inst.cluster_of_); !s.ok())
    return s;
  inst.num_vertices_ = num_vertices;
  inst.clusters_ = std::move(clusters);
  for (auto& cl : inst.clusters_) std::sort(cl.begin(), cl.end());
  inst.storage_ = CostStorage::kCallback;
  inst.symmetric_ = false;
  // Unknown without evaluating everything; a safe scale for the missing-edge penalty.
  inst.max_finite_cost_ = 1e9;
  inst.callback_ = std::move(cost);
  return inst;
}

absl::Status GtspInstance::SetSymmetricCosts(const std::vector<GtspEdge>& edges) {
  if (storage_ != CostStorage::kDense || !symmetric_) {
    return absl::FailedPreconditionError(
        "gtsp: costs are set in place only in a dense symmetric instance");
  }
  for (size_t i = 0; i < edges.size(); ++i) {
    if (absl::Status s = ValidateEdge(i, edges[i], num_vertices_); !s.ok()) return s;
  }
  // The largest finite cost grows with the edges set; only when an edge that held it
  // changes can it shrink, and then the matrix is read again.
  const auto n = static_cast<size_t>(num_vertices_);
  bool max_may_shrink = false;
  for (const GtspEdge& e : edges) {
    if (e.from == e.to) continue;
    double& forth = dense_[static_cast<size_t>(e.from) * n + e.to];
    max_may_shrink |= forth == max_finite_cost_ && e.cost != forth;
    forth = e.cost;
    dense_[static_cast<size_t>(e.to) * n + e.from] = e.cost;
    if (std::isfinite(e.cost)) max_finite_cost_ = std::max(max_finite_cost_, e.cost);
  }
  if (max_may_shrink) {
    max_finite_cost_ = 0.0;
    for (const double c : dense_) {
      if (std::isfinite(c)) max_finite_cost_ = std::max(max_finite_cost_, c);
    }
  }
  return absl::OkStatus();
}

void GtspInstance::BuildClusterDirectory() {
  rank_.assign(num_vertices_, 0);
  for (const auto& cl : clusters_) {
    for (size_t i = 0; i < cl.size(); ++i) rank_[cl[i]] = static_cast<int>(i);
  }
  dir_start_.assign(num_vertices_ + 1, 0);
  dir_cluster_.clear();
  dir_begin_.clear();
  for (int u = 0; u < num_vertices_; ++u) {
    for (size_t k = row_start_[u]; k < row_start_[u + 1]; ++k) {
      const int c = cluster_of_[col_[k]];
      if (k == row_start_[u] || c != dir_cluster_.back()) {
        dir_cluster_.push_back(c);
        dir_begin_.push_back(k);
      }
    }
    dir_start_[u + 1] = dir_cluster_.size();
  }
  dir_begin_.push_back(col_.size());
}

double GtspInstance::SparseCost(int u, int v) const {
  if (u == v) return 0.0;
  // The run of u's edges into v's cluster, then v in it: directly when the run holds the
  // whole cluster (the common case of robot instances), else by bisection.
  const int c = cluster_of_[v];
  const int* first = dir_cluster_.data() + dir_start_[u];
  const int* last = dir_cluster_.data() + dir_start_[u + 1];
  const int* run = std::lower_bound(first, last, c);
  if (run == last || *run != c) return kNoEdge;
  const auto r = static_cast<size_t>(run - dir_cluster_.data());
  const size_t begin = dir_begin_[r];
  const size_t end = dir_begin_[r + 1];
  if (end - begin == clusters_[c].size()) return val_[begin + rank_[v]];
  const int* it = std::lower_bound(col_.data() + begin, col_.data() + end, v);
  if (it == col_.data() + end || *it != v) return kNoEdge;
  return val_[static_cast<size_t>(it - col_.data())];
}

std::pair<const int*, const int*> GtspInstance::OutNeighbours(int u) const {
  if (storage_ != CostStorage::kSparse) return {nullptr, nullptr};
  return {col_.data() + row_start_[u], col_.data() + row_start_[u + 1]};
}

size_t GtspInstance::memory_bytes() const {
  size_t bytes = dense_.capacity() * sizeof(double) + row_start_.capacity() * sizeof(size_t) +
                 col_.capacity() * sizeof(int) + val_.capacity() * sizeof(double) +
                 cluster_of_.capacity() * sizeof(int) +
                 (rank_.capacity() + dir_cluster_.capacity()) * sizeof(int) +
                 (dir_start_.capacity() + dir_begin_.capacity()) * sizeof(size_t);
  for (const auto& cl : clusters_) bytes += cl.capacity() * sizeof(int);
  return bytes;
}

double GtspInstance::TourCost(const std::vector<int>& vertices) const {
  double total = 0.0;
  const size_t m = vertices.size();
  for (size_t i = 0; i < m; ++i) total += Cost(vertices[i], vertices[(i + 1) % m]);
  return total;
}

absl::Status GtspInstance::ValidateTour(const std::vector<int>& vertices) const {
  if (static_cast<int>(vertices.size()) != num_clusters()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "tour has ", vertices.size(), " vertices, the instance ", num_clusters(), " clusters"));
  }
  std::vector<bool> seen(num_clusters(), false);
  for (size_t i = 0; i < vertices.size(); ++i) {
    const int v = vertices[i];
    if (v < 0 || v >= num_vertices_) {
      return absl::InvalidArgumentError(absl::StrCat("tour[", i, "]: vertex ", v, " is unknown"));
    }
    if (seen[cluster_of_[v]]) {
      return absl::InvalidArgumentError(
          absl::StrCat("tour[", i, "]: cluster ", cluster_of_[v], " is visited twice"));
    }
    seen[cluster_of_[v]] = true;
  }
  return absl::OkStatus();
}

}  // namespace taskseq::gtsp
