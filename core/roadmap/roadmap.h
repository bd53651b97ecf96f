#pragma once

/// @file
/// The implicit sparse random geometric graph (RGG) over the free joint space: Poisson-disk
/// nodes, and an edge between every two nodes within the connection radius (capped at the
/// nearest max_neighbours). Edges start out unknown and are collision-checked lazily, when
/// a search wants one; the verdict (valid or invalid) is kept, so later searches and later
/// solves reuse it. Continuous joints wrap: nodes connect across +-pi.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include "absl/status/statusor.h"

#include "core/collision/motion_checker.h"
#include "core/common/memory_budget.h"
#include "core/common/progress.h"
#include "core/common/termination.h"
#include "core/roadmap/poisson_disk.h"

namespace taskseq::roadmap {

/// What is known of an edge.
enum class EdgeState : uint8_t { kUnknown = 0, kValid = 1, kInvalid = 2 };

/// Options of Roadmap::Build.
struct RoadmapOptions {
  PoissonDiskOptions sampling;
  /// Connection radius as a multiple of the mean sample spacing (sqrt-free estimate from the
  /// box volume and count); used when connection_radius is 0.
  double connection_factor = 2.5;
  double connection_radius = 0.0;  ///< [rad]; 0 derives it from connection_factor.
  int max_neighbours = 24;         ///< Per node, nearest first; at most kMaxNeighbours.
  /// Most neighbours per node (memory grows with it; beyond a few dozen nothing gains).
  static constexpr int kMaxNeighbours = 1000;
};

/// The roadmap: immutable nodes and neighbour lists, plus a lazily filled, thread-safe
/// cache of edge verdicts. Move-only.
class Roadmap {
 public:
  /// Samples and connects. Progress stage "roadmap". Cancelled or DeadlineExceeded, soon
  /// after `stop` trips; FailedPrecondition if no free sample is found at all. With `memory`,
  /// EstimateBuildBytes is charged to it first (ResourceExhausted, nothing built, when it does
  /// not fit) and what the roadmap does not keep is released after.
  static absl::StatusOr<Roadmap> Build(const kinematics::JointSpace& space,
                                       const collision::ConfigurationChecker& checker,
                                       const RoadmapOptions& options,
                                       const common::Termination& stop = {},
                                       const common::ProgressSink& progress = {},
                                       common::MemoryBudget* memory = nullptr);

  /// A roadmap on `nodes` (free configurations of `space`, such as another roadmap's over a
  /// window of it: a window 2pi wide is a fundamental domain of the torus) connected as Build
  /// connects its samples, without sampling. Errors as Build's.
  static absl::StatusOr<Roadmap> FromFreeNodes(const kinematics::JointSpace& space,
                                               std::vector<Eigen::VectorXd> nodes,
                                               const RoadmapOptions& options,
                                               const common::Termination& stop = {},
                                               const common::ProgressSink& progress = {},
                                               common::MemoryBudget* memory = nullptr);

  /// The nodes.
  const std::vector<Eigen::VectorXd>& nodes() const { return nodes_; }

  /// What Build needs at its peak [bytes] for `dof` joints, estimated from the node count
  /// and neighbour cap (it errs high).
  static double EstimateBuildBytes(int dof, const RoadmapOptions& options);

  Roadmap(Roadmap&&) noexcept;
  Roadmap& operator=(Roadmap&&) noexcept;
  ~Roadmap();

  /// Number of nodes.
  int num_nodes() const { return static_cast<int>(nodes_.size()); }

  /// Node i's configuration.
  const Eigen::VectorXd& node(int i) const { return nodes_[i]; }

  /// The connection radius in use [rad].
  double connection_radius() const { return connection_radius_; }

  /// Node i's neighbours: [begin, end) indices into neighbour() / edge_of().
  size_t neighbours_begin(int i) const { return row_start_[i]; }
  size_t neighbours_end(int i) const { return row_start_[i + 1]; }
  int neighbour(size_t k) const { return col_[k]; }
  double length(size_t k) const { return length_[k]; }
  /// The undirected edge id of neighbour entry k (both directions share it).
  int edge_of(size_t k) const { return edge_id_[k]; }

  /// Number of undirected edges.
  int num_edges() const { return static_cast<int>(edge_state_.size()); }

  /// The cached verdict of an edge.
  EdgeState state(int edge) const {
    return static_cast<EdgeState>(edge_state_[edge].load(std::memory_order_relaxed));
  }

  /// Returns the verdict of edge `edge` between nodes a and b, checking it with `motion`
  /// if unknown (thread-safe; concurrent checks of one edge agree).
  bool EnsureValid(int edge, int a, int b, const collision::MotionChecker& motion) const;

  /// Nodes within `radius` of q (torus-aware), nearest first, at most `max_count`.
  std::vector<std::pair<int, double>> Near(const Eigen::VectorXd& q, double radius,
                                           int max_count) const;

  /// Counts of edges by state.
  int CountEdges(EdgeState s) const;

  /// Bytes: magic, version, the joint-space fingerprint, nodes, neighbour lists, edge
  /// verdicts, and a checksum.
  std::string Serialize() const;

  /// Reads Serialize()'s bytes back for `space` (whose fingerprint must match).
  /// InvalidArgument for truncated, corrupt or mismatched data.
  static absl::StatusOr<Roadmap> Deserialize(const std::string& bytes,
                                             const kinematics::JointSpace& space);

  /// Memory held [bytes].
  size_t memory_bytes() const;

 private:
  struct Index;
  explicit Roadmap(kinematics::JointSpace space);
  // Build without its memory accounting.
  static absl::StatusOr<Roadmap> SampleAndConnect(const kinematics::JointSpace& space,
                                                  const collision::ConfigurationChecker& checker,
                                                  const RoadmapOptions& options,
                                                  const common::Termination& stop,
                                                  const common::ProgressSink& progress);
  // FromFreeNodes without its memory accounting.
  static absl::StatusOr<Roadmap> ConnectNodes(const kinematics::JointSpace& space,
                                              std::vector<Eigen::VectorXd> nodes,
                                              const RoadmapOptions& options,
                                              const common::Termination& stop,
                                              const common::ProgressSink& progress);
  void BuildIndex();
  // 3^c for c continuous joints: the shifted images of a point Near queries.
  int NearImages() const;
  // Whether Near scans node_matrix_ rather than querying NearImages() images.
  bool ScansForNear() const;
  // Near by one pass over the nodes, for `q_normal` normalised.
  std::vector<std::pair<int, double>> NearByScan(const Eigen::VectorXd& q_normal, double radius,
                                                 int max_count) const;
  // False when `stop` tripped first (the roadmap is then unusable).
  bool Connect(int max_neighbours, const common::Termination& stop);

  // Edge verdicts, one atomic byte per undirected edge.
  struct StateArray {
    std::unique_ptr<std::atomic<uint8_t>[]> data;
    size_t count = 0;
    void Reset(size_t n);
    size_t size() const { return count; }
    std::atomic<uint8_t>& operator[](size_t i) const { return data[i]; }
  };

  kinematics::JointSpace space_;
  std::vector<Eigen::VectorXd> nodes_;
  double connection_radius_ = 0.0;
  std::vector<size_t> row_start_;
  std::vector<int> col_;
  std::vector<double> length_;
  std::vector<int> edge_id_;
  StateArray edge_state_;
  std::unique_ptr<Index> index_;
  Eigen::ArrayXXd node_matrix_;  // The nodes as rows (a column per joint), when ScansForNear().
};

}  // namespace taskseq::roadmap
