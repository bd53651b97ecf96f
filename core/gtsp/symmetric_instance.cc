#include "core/gtsp/symmetric_instance.h"

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"

namespace taskseq::gtsp {

namespace {

constexpr int kDenseUpTo = 4096;

}  // namespace

absl::StatusOr<ChargedInstance> BuildSymmetricInstance(std::vector<std::vector<int>> clusters,
                                                       int num_vertices,
                                                       const std::vector<GtspEdge>& edges,
                                                       common::MemoryBudget& memory,
                                                       const common::Termination& stop) {
  const size_t n = static_cast<size_t>(num_vertices);
  const bool dense = num_vertices <= kDenseUpTo;
  // The instance (a matrix, or adjacency lists both ways) and the solver's copy of it.
  const double bytes =
      2.0 * (dense ? static_cast<double>(n) * static_cast<double>(n) * sizeof(double)
                   : 2.0 * static_cast<double>(edges.size()) * sizeof(GtspEdge));
  TASKSEQ_ASSIGN_OR_RETURN(
      common::ScopedCharge charge,
      common::ScopedCharge::Make(
          memory, bytes,
          absl::StrCat("the GTSP instance (", n, " configurations, ", edges.size(), " edges)")));
  if (!dense) {
    TASKSEQ_ASSIGN_OR_RETURN(GtspInstance instance,
                             GtspInstance::FromEdges(std::move(clusters), edges, true));
    return ChargedInstance{std::move(instance), std::move(charge)};
  }
  // 4096 vertices make a 128 MiB matrix, a few hundred ms to fill and check: the stop is
  // polled every row, and every kEdgesPerPoll edges.
  constexpr size_t kEdgesPerPoll = 1 << 16;
  CostMatrix matrix;
  matrix.reserve(n * n);
  for (size_t u = 0; u < n; ++u) {
    if (stop.ShouldStop()) return common::StopStatus(stop, "gtsp");
    matrix.insert(matrix.end(), n, kNoEdge);
    matrix[u * n + u] = 0.0;
  }
  for (size_t i = 0; i < edges.size(); ++i) {
    if (i % kEdgesPerPoll == 0 && stop.ShouldStop()) return common::StopStatus(stop, "gtsp");
    const GtspEdge& e = edges[i];
    matrix[static_cast<size_t>(e.from) * n + e.to] = e.cost;
    matrix[static_cast<size_t>(e.to) * n + e.from] = e.cost;
  }
  TASKSEQ_ASSIGN_OR_RETURN(GtspInstance instance,
                           GtspInstance::FromMatrix(std::move(clusters), std::move(matrix), stop));
  return ChargedInstance{std::move(instance), std::move(charge)};
}

}  // namespace taskseq::gtsp
