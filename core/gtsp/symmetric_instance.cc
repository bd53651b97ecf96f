#include "core/gtsp/symmetric_instance.h"

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"

namespace taskseq::gtsp {

namespace {

constexpr int kDenseUpTo = 4096;

}  // namespace

absl::StatusOr<ChargedInstance> BuildSymmetricInstance(std::vector<std::vector<int>> clusters,
                                                       int num_vertices,
                                                       const std::vector<GtspEdge>& edges,
                                                       common::MemoryBudget& memory) {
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
  CostMatrix matrix(n * n, kNoEdge);
  for (size_t v = 0; v < n; ++v) matrix[v * n + v] = 0.0;
  for (const GtspEdge& e : edges) {
    matrix[static_cast<size_t>(e.from) * n + e.to] = e.cost;
    matrix[static_cast<size_t>(e.to) * n + e.from] = e.cost;
  }
  TASKSEQ_ASSIGN_OR_RETURN(GtspInstance instance,
                           GtspInstance::FromMatrix(std::move(clusters), std::move(matrix)));
  return ChargedInstance{std::move(instance), std::move(charge)};
}

}  // namespace taskseq::gtsp
