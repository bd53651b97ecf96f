#include "core/sequencing/correlation.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/common/point_index.h"
#include "core/common/status_macros.h"
#include "core/geometry/task_distance.h"

namespace taskseq::sequencing {

namespace {

absl::Status ValidateOptions(const CorrelationOptions& options) {
  if (options.k < 0)
    return absl::InvalidArgumentError(absl::StrCat("correlation.k: ", options.k, " is negative"));
  if (!std::isfinite(options.radius) || options.radius < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("correlation.radius: must be finite and >= 0, got ", options.radius));
  }
  if (!std::isfinite(options.lambda) || options.lambda < 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat("correlation.lambda: must be finite and >= 0, got ", options.lambda));
  }
  return absl::OkStatus();
}

// Directed neighbour lists hold each pair once or twice: past 2 * max_pairs entries, the
// pairs are more than max_pairs.
absl::Status CheckPairBound(const CorrelationOptions& options, long directed_entries) {
  if (options.max_pairs <= 0 || directed_entries <= 2 * options.max_pairs) return absl::OkStatus();
  return absl::ResourceExhaustedError(
      absl::StrCat("correlation: more than ", options.max_pairs, " correlated task pairs"));
}

struct Candidate {
  double d;
  int index;
  bool operator<(const Candidate& o) const { return d < o.d || (d == o.d && index < o.index); }
};

// Adds i's own neighbourhood (kNN by d, then radius by d) to `directed`; `candidates`
// holds (d, j) for every j != i whose d is known, and must contain every j within
// max(radius, k-th smallest d).
void SelectNeighbours(std::vector<Candidate>& candidates, const CorrelationOptions& options,
                      std::vector<int>& out) {
  std::sort(candidates.begin(), candidates.end());
  for (size_t rank = 0; rank < candidates.size(); ++rank) {
    if (static_cast<int>(rank) < options.k || candidates[rank].d <= options.radius) {
      out.push_back(candidates[rank].index);
    } else {
      break;
    }
  }
}

TaskCorrelation Symmetrize(std::vector<std::vector<int>> directed) {
  const int n = static_cast<int>(directed.size());
  TaskCorrelation result;
  result.neighbours.assign(n, {});
  for (int i = 0; i < n; ++i) {
    for (int j : directed[i]) {
      result.neighbours[i].push_back(j);
      result.neighbours[j].push_back(i);
    }
  }
  for (auto& list : result.neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return result;
}

}  // namespace

size_t TaskCorrelation::num_pairs() const {
  size_t twice = 0;
  for (const auto& list : neighbours) twice += list.size();
  return twice / 2;
}

std::vector<std::pair<int, int>> TaskCorrelation::Pairs() const {
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(num_pairs());
  for (int i = 0; i < static_cast<int>(neighbours.size()); ++i) {
    for (int j : neighbours[i]) {
      if (i < j) pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

int TaskCorrelation::NumComponents() const {
  const int n = static_cast<int>(neighbours.size());
  std::vector<bool> seen(n, false);
  std::vector<int> todo;
  int components = 0;
  for (int start = 0; start < n; ++start) {
    if (seen[start]) continue;
    ++components;
    seen[start] = true;
    todo.push_back(start);
    while (!todo.empty()) {
      const int i = todo.back();
      todo.pop_back();
      for (const int j : neighbours[i]) {
        if (!seen[j]) {
          seen[j] = true;
          todo.push_back(j);
        }
      }
    }
  }
  return components;
}

double TaskDistance(const CorrelationTask& a, const CorrelationTask& b, double lambda) {
  return geometry::TaskDistance(a.X_WK, b.X_WK, lambda, a.position_only || b.position_only);
}

absl::StatusOr<TaskCorrelation> CorrelateTasks(const std::vector<CorrelationTask>& tasks,
                                               const CorrelationOptions& options) {
  if (absl::Status s = ValidateOptions(options); !s.ok()) return s;
  const int n = static_cast<int>(tasks.size());
  if (n <= 1) return TaskCorrelation{std::vector<std::vector<int>>(n)};
  if (options.k >= n - 1) return CorrelateTasksBruteForce(tasks, options);

  Eigen::MatrixXd positions(3, n);
  for (int i = 0; i < n; ++i) positions.col(i) = tasks[i].X_WK.translation();
  const common::PointIndex index(positions);

  std::vector<std::vector<int>> directed(n);
  long entries = 0;
  std::vector<Candidate> candidates;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = tasks[i].X_WK.translation();
    // Bound for the kNN part: the k-th smallest d among the k nearest in position is an
    // upper bound on the true k-th smallest d, and d >= e_t means nothing farther than it
    // in position can be closer in d.
    double bound = options.radius;
    if (options.k > 0) {
      candidates.clear();
      for (const common::PointNeighbour& nb : index.Nearest(p, options.k + 1)) {
        if (nb.index == i) continue;
        candidates.push_back({TaskDistance(tasks[i], tasks[nb.index], options.lambda), nb.index});
      }
      std::sort(candidates.begin(), candidates.end());
      const double kth = candidates[std::min<size_t>(options.k, candidates.size()) - 1].d;
      bound = std::max(bound, kth);
    }
    candidates.clear();
    for (const common::PointNeighbour& nb : index.WithinRadius(p, bound)) {
      if (nb.index == i) continue;
      const double d = TaskDistance(tasks[i], tasks[nb.index], options.lambda);
      if (d <= bound) candidates.push_back({d, nb.index});
    }
    SelectNeighbours(candidates, options, directed[i]);
    entries += static_cast<long>(directed[i].size());
    TASKSEQ_RETURN_IF_ERROR(CheckPairBound(options, entries));
  }
  return Symmetrize(std::move(directed));
}

absl::StatusOr<TaskCorrelation> CorrelateTasksBruteForce(const std::vector<CorrelationTask>& tasks,
                                                         const CorrelationOptions& options) {
  if (absl::Status s = ValidateOptions(options); !s.ok()) return s;
  const int n = static_cast<int>(tasks.size());
  std::vector<std::vector<int>> directed(n);
  long entries = 0;
  std::vector<Candidate> candidates;
  for (int i = 0; i < n; ++i) {
    candidates.clear();
    for (int j = 0; j < n; ++j) {
      if (j != i) candidates.push_back({TaskDistance(tasks[i], tasks[j], options.lambda), j});
    }
    SelectNeighbours(candidates, options, directed[i]);
    entries += static_cast<long>(directed[i].size());
    TASKSEQ_RETURN_IF_ERROR(CheckPairBound(options, entries));
  }
  return Symmetrize(std::move(directed));
}

}  // namespace taskseq::sequencing
