// RoboTSP's tour: a TSP over the task positions, then the best configuration per task for
// that order. It is the baseline's answer, and the seed of ours.
#include <functional>
#include <map>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"
#include "core/geometry/point_tour.h"
#include "core/sequencing/stages.h"

namespace taskseq::sequencing {

namespace {

using LegCost = std::function<double(int, int)>;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Clusters (ids[k] names cluster k, at points[k]) in the order of an earlier tour's ids;
// clusters it does not name are inserted, one by one in index order, where they lengthen the
// closed task-space tour least.
std::vector<int> WarmClusterOrder(const std::vector<std::string>& ids,
                                  const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<std::string>& warm) {
  std::map<std::string, int> cluster_of;
  for (size_t k = 0; k < ids.size(); ++k) cluster_of.emplace(ids[k], static_cast<int>(k));
  std::vector<int> order;
  std::vector<bool> placed(ids.size(), false);
  for (const std::string& id : warm) {
    const auto it = cluster_of.find(id);
    if (it == cluster_of.end() || placed[it->second]) continue;
    placed[it->second] = true;
    order.push_back(it->second);
  }
  for (size_t k = 0; k < ids.size(); ++k) {
    if (placed[k]) continue;
    size_t best_at = order.size();
    double best = kInf;
    for (size_t i = 0; i < order.size(); ++i) {
      const Eigen::Vector3d& a = points[order[i]];
      const Eigen::Vector3d& b = points[order[(i + 1) % order.size()]];
      const double added = (a - points[k]).norm() + (points[k] - b).norm() - (a - b).norm();
      if (added < best) {
        best = added;
        best_at = i + 1;
      }
    }
    order.insert(order.begin() + static_cast<long>(best_at), static_cast<int>(k));
  }
  return order;
}

// The shortest path through the layers from configuration s in layers[start] back to it;
// infinite (and no choice) when every path has a blocked step, or `stop` tripped.
double LayeredPathFrom(int s, size_t start, const std::vector<std::vector<int>>& layers,
                       const LegCost& leg_cost, const common::Termination& stop,
                       std::vector<int>& choice) {
  const size_t m = layers.size();
  std::vector<std::vector<double>> cost(m);
  std::vector<std::vector<int>> parent(m);
  cost[0] = {0.0};
  std::vector<int> prev_layer = {s};
  for (size_t k = 1; k < m; ++k) {
    if (stop.ShouldStop()) return kInf;
    const std::vector<int>& layer = layers[(start + k) % m];
    cost[k].assign(layer.size(), kInf);
    parent[k].assign(layer.size(), -1);
    for (size_t j = 0; j < layer.size(); ++j) {
      for (size_t i = 0; i < prev_layer.size(); ++i) {
        const double c = cost[k - 1][i] + leg_cost(prev_layer[i], layer[j]);
        if (c < cost[k][j]) {
          cost[k][j] = c;
          parent[k][j] = static_cast<int>(i);
        }
      }
    }
    prev_layer = layer;
  }
  double best = kInf;
  int best_end = -1;
  for (size_t j = 0; j < prev_layer.size(); ++j) {
    const double c = cost[m - 1][j] + leg_cost(prev_layer[j], s);
    if (c < best) {
      best = c;
      best_end = static_cast<int>(j);
    }
  }
  choice.clear();
  if (best_end < 0) return kInf;
  choice.assign(m, -1);
  int at = best_end;
  for (size_t k = m - 1; k >= 1; --k) {
    choice[(start + k) % m] = layers[(start + k) % m][at];
    at = parent[k][at];
  }
  choice[start] = s;
  return best;
}

// The best configuration per layer for a fixed cyclic order of layers (a layered shortest
// path, from each configuration of the smallest layer); empty when every choice has a leg
// of infinite cost.
std::vector<int> BestForLayers(const std::vector<std::vector<int>>& layers, const LegCost& leg_cost,
                               const common::Termination& stop) {
  const size_t m = layers.size();
  if (m == 0) return {};
  if (m == 1) return {layers[0][0]};
  size_t start = 0;
  for (size_t i = 1; i < m; ++i) {
    if (layers[i].size() < layers[start].size()) start = i;
  }
  double best = kInf;
  std::vector<int> best_choice;
  std::vector<int> choice;
  for (int s : layers[start]) {
    const double c = LayeredPathFrom(s, start, layers, leg_cost, stop, choice);
    if (c < best) {
      best = c;
      best_choice = choice;
    }
  }
  return best_choice;
}

// The closed task-space TSP tour over `points` (home, if any, last and first in the tour).
absl::StatusOr<std::vector<int>> TaskSpaceOrder(SolveState& state,
                                                const std::vector<Eigen::Vector3d>& points) {
  const int m = static_cast<int>(points.size());
  // Neighbour lists, the k-d tree, the tour and its journal: about 200 bytes a task.
  TASKSEQ_ASSIGN_OR_RETURN(
      const common::ScopedCharge charge,
      common::ScopedCharge::Make(state.memory, 200.0 * m,
                                 absl::StrCat("the task-space tour (", m, " tasks)")));
  geometry::PointTourOptions options;
  options.seed = state.options.seed;
  return geometry::SolvePointTour(points, state.configs.home >= 0 ? m - 1 : -1, options,
                                  state.stop);
}

}  // namespace

absl::StatusOr<std::vector<int>> TaskSpaceClusterOrder(SolveState& state, bool use_warm_start) {
  const Problem& problem = state.problem;
  std::vector<Eigen::Vector3d> points;
  for (int t : state.configs.reachable) points.push_back(problem.tasks[t].X_WK.translation());
  if (state.configs.home >= 0) {
    points.push_back(problem.cell->CalcToolPose(*problem.q_home).translation());
  }
  if (!use_warm_start || problem.warm_start_order.empty()) return TaskSpaceOrder(state, points);
  std::vector<std::string> ids;
  for (int t : state.configs.reachable) ids.push_back(problem.tasks[t].id);
  if (state.configs.home >= 0) ids.emplace_back("home");
  return WarmClusterOrder(ids, points, problem.warm_start_order);
}

absl::StatusOr<std::vector<int>> BestConfigurationsForOrder(
    const SolveState& state, const std::vector<int>& order,
    const std::set<roadmap::PairKey>& blocked) {
  std::vector<std::vector<int>> layers;
  for (int cluster : order) layers.push_back(state.clusters[cluster]);
  const std::vector<Eigen::VectorXd>& qs = state.configs.qs;
  std::vector<int> best = BestForLayers(
      layers,
      [&](int a, int b) {
        return blocked.count(roadmap::MakePairKey(a, b)) ? kInf
                                                         : state.space.Distance(qs[a], qs[b]);
      },
      state.stop);
  // Large clusters make it long (their sizes squared, per layer): it stops when told to.
  TASKSEQ_RETURN_IF_ERROR(common::StopStatus(state.stop, "configurations for the order"));
  return best;
}

}  // namespace taskseq::sequencing
