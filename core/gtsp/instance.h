#pragma once

/// @file
/// A Generalised TSP instance: vertices partitioned into clusters, and directed costs.
/// A tour visits exactly one vertex of every cluster and returns to its start.
/// Costs come as a dense matrix (GTSP-LIB), a sparse edge list (robot instances, where only
/// correlated clusters have edges), or a callback. A missing edge costs +infinity.

#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/huge_pages.h"
#include "core/common/termination.h"

namespace taskseq::gtsp {

/// The cost of a missing edge.
inline constexpr double kNoEdge = std::numeric_limits<double>::infinity();

/// A dense cost matrix, row-major: large ones are backed by huge pages.
using CostMatrix = std::vector<double, common::HugePageAllocator<double>>;

/// One directed edge of a sparse instance.
struct GtspEdge {
  int from = 0;
  int to = 0;
  double cost = 0.0;
};

/// How an instance stores its costs.
enum class CostStorage { kDense, kSparse, kCallback };

/// A GTSP instance. Move-only (it may hold a large matrix); all queries are const and
/// thread-safe.
class GtspInstance {
 public:
  /// Dense: `costs` is row-major n x n, costs[u * n + v] = cost of u -> v (+inf allowed,
  /// NaN and negative values are not). `clusters` must partition 0..n-1. Its check of every
  /// entry stops when `stop` trips (Cancelled or DeadlineExceeded).
  static absl::StatusOr<GtspInstance> FromMatrix(
      std::vector<std::vector<int>> clusters, CostMatrix costs,
      const common::Termination& stop = common::Termination());

  /// Sparse: every edge not listed costs +inf. With `symmetric`, each edge also gives its
  /// reverse. Duplicate edges keep the cheapest.
  static absl::StatusOr<GtspInstance> FromEdges(std::vector<std::vector<int>> clusters,
                                                const std::vector<GtspEdge>& edges, bool symmetric);

  /// Callback: cost(u, v) is called on demand, from several threads at once, and must be
  /// deterministic. Instances of up to 2048 vertices cache it as a dense matrix.
  static absl::StatusOr<GtspInstance> FromCallback(std::vector<std::vector<int>> clusters,
                                                   int num_vertices,
                                                   std::function<double(int, int)> cost);

  GtspInstance(GtspInstance&&) noexcept = default;
  GtspInstance& operator=(GtspInstance&&) noexcept = default;
  GtspInstance(const GtspInstance&) = delete;
  GtspInstance& operator=(const GtspInstance&) = delete;

  /// Dense symmetric storage only: sets each edge's cost both ways (an edge from a vertex to
  /// itself is passed over), leaving the instance as FromMatrix would build it with these
  /// costs. For costs that change between solves, e.g. legs checked in a lazy loop.
  /// InvalidArgument naming the first bad edge, and nothing changed; FailedPrecondition for
  /// other storages.
  absl::Status SetSymmetricCosts(const std::vector<GtspEdge>& edges);

  /// Number of vertices.
  int num_vertices() const { return num_vertices_; }

  /// Number of clusters (sets).
  int num_clusters() const { return static_cast<int>(clusters_.size()); }

  /// The vertices of cluster c, ascending.
  const std::vector<int>& cluster(int c) const { return clusters_[c]; }

  /// The cluster vertex v belongs to.
  int cluster_of(int v) const { return cluster_of_[v]; }

  /// Cost of the directed edge u -> v; kNoEdge when absent. Cost(v, v) is 0.
  double Cost(int u, int v) const {
    switch (storage_) {
      case CostStorage::kDense:
        return dense_[static_cast<size_t>(u) * num_vertices_ + v];
      case CostStorage::kSparse:
        return SparseCost(u, v);
      case CostStorage::kCallback:
        break;
    }
    return u == v ? 0.0 : callback_(u, v);
  }

  /// How costs are stored.
  CostStorage storage() const { return storage_; }

  /// Whether Cost(u, v) == Cost(v, u) for all pairs (checked for dense and sparse storage;
  /// assumed false for callbacks).
  bool symmetric() const { return symmetric_; }

  /// Out-neighbours of u with finite cost (sparse storage only; empty otherwise).
  std::pair<const int*, const int*> OutNeighbours(int u) const;

  /// Largest finite edge cost (0 if none); used to scale the penalty for missing edges.
  double max_finite_cost() const { return max_finite_cost_; }

  /// Bytes held by the cost storage and cluster tables.
  size_t memory_bytes() const;

  /// Sum of the edge costs along the closed tour `vertices` (kNoEdge if an edge is missing).
  double TourCost(const std::vector<int>& vertices) const;

  /// OK if `vertices` visits each cluster exactly once; InvalidArgument saying why if not.
  absl::Status ValidateTour(const std::vector<int>& vertices) const;

 private:
  GtspInstance() = default;
  static absl::Status ValidateClusters(const std::vector<std::vector<int>>& clusters,
                                       int num_vertices, std::vector<int>& cluster_of);
  void BuildClusterDirectory();
  double SparseCost(int u, int v) const;

  int num_vertices_ = 0;
  std::vector<std::vector<int>> clusters_;
  std::vector<int> cluster_of_;
  CostStorage storage_ = CostStorage::kDense;
  bool symmetric_ = false;
  double max_finite_cost_ = 0.0;
  CostMatrix dense_;
  // CSR adjacency for sparse storage; within each row, targets by cluster, then ascending.
  std::vector<size_t> row_start_;
  std::vector<int> col_;
  std::vector<double> val_;
  // Each row's directory of runs (one per target cluster, clusters ascending): run r holds
  // the edges col_[dir_begin_[r] .. dir_begin_[r + 1]) into cluster dir_cluster_[r]; row u's
  // runs are dir_start_[u] .. dir_start_[u + 1]. rank_[v] is v's index in its cluster.
  std::vector<size_t> dir_start_;
  std::vector<int> dir_cluster_;
  std::vector<size_t> dir_begin_;
  std::vector<int> rank_;
  std::function<double(int, int)> callback_;
};

}  // namespace taskseq::gtsp
