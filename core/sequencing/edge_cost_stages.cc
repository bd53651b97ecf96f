// Stages around step 2: the roadmap, the edge-cost oracle, and step 1's correlated pairs.
#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/common/random.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"
#include "core/gtsp/instance.h"
#include "core/sequencing/stages.h"

namespace taskseq::sequencing {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Bytes a correlated pair costs the pipeline beyond what the oracle keeps: its key in the
// pair list and its GTSP edge.
constexpr double kPairListBytes = sizeof(roadmap::PairKey) + sizeof(gtsp::GtspEdge);

// Appends every configuration pair of clusters i and j to `pairs`.
void AppendClusterPairs(const SolveState& state, int i, int j,
                        std::vector<roadmap::PairKey>& pairs) {
  for (int a : state.clusters[i]) {
    for (int b : state.clusters[j]) pairs.push_back(roadmap::MakePairKey(a, b));
  }
}

// Configuration pairs of the correlated task pairs (clusters by reachable index), and each
// configuration with home.
std::vector<roadmap::PairKey> ConfigurationPairs(const SolveState& state,
                                                 const TaskCorrelation& correlated) {
  std::vector<roadmap::PairKey> pairs;
  for (const auto& [i, j] : correlated.Pairs()) AppendClusterPairs(state, i, j, pairs);
  const int home = state.configs.home;
  if (home >= 0) {
    for (int a = 0; a < static_cast<int>(state.configs.qs.size()); ++a) {
      if (a != home) pairs.push_back(roadmap::MakePairKey(a, home));
    }
  }
  return pairs;
}

// The configuration of task `task` (-1: home) at `q`, within rounding; -1 when none.
int ConfigurationAt(const SolveState& state, int task, const Eigen::VectorXd& q) {
  constexpr double kSame = 1e-9;  // [rad]
  if (task < 0) {
    const int home = state.configs.home;
    return home >= 0 && state.space.Distance(state.configs.qs[home], q) < kSame ? home : -1;
  }
  if (task >= static_cast<int>(state.configs.of_task.size())) return -1;
  for (const int c : state.configs.of_task[task]) {
    if (state.space.Distance(state.configs.qs[c], q) < kSame) return c;
  }
  return -1;
}

}  // namespace

absl::Status BuildRoadmap(SolveState& state) {
  state.clock.Next("roadmap");
  if (state.roadmap == nullptr) {
    roadmap::RoadmapOptions o = state.options.roadmap;
    o.sampling.seed = common::DeriveSeed(state.options.seed, 1);
    o.sampling.num_threads = state.options.num_threads;
    TASKSEQ_ASSIGN_OR_RETURN(roadmap::Roadmap built,
                             roadmap::Roadmap::Build(state.space, state.problem.cell->checker(), o,
                                                     state.stop, state.progress, &state.memory));
    state.own_roadmap = std::make_unique<roadmap::Roadmap>(std::move(built));
    state.roadmap = state.own_roadmap.get();
  }
  state.result.stats.roadmap_nodes = state.roadmap->num_nodes();
  return common::StopStatus(state.stop, "roadmap");
}

absl::Status MakeEdgeCosts(SolveState& state, bool lazy) {
  roadmap::EdgeCostContext context;
  context.roadmap = state.roadmap;
  context.motion = &state.motion;
  context.configs = &state.configs.qs;
  context.options = state.options.edge_costs;
  context.options.num_threads = state.options.num_threads;
  context.cache = state.problem.leg_cache;
  state.lazy = lazy;
  if (lazy) {
    state.edge_costs = std::make_unique<roadmap::LazyEdgeCosts>(context);
  } else {
    state.edge_costs = std::make_unique<roadmap::EagerEdgeCosts>(context);
  }
  return absl::OkStatus();
}

std::vector<ConfigurationLeg> RaisedLegsSharedWith(const SolveState& state,
                                                   const kinematics::JointSpace& other) {
  std::vector<ConfigurationLeg> raised;
  if (!state.edge_costs) return raised;
  const Configurations& configs = state.configs;
  state.edge_costs->ForEachChecked(
      [&](const roadmap::PairKey& key, const roadmap::CostEstimate& estimate) {
        const Eigen::VectorXd& q_a = configs.qs[key.first];
        const Eigen::VectorXd& q_b = configs.qs[key.second];
        const double distance = state.space.Distance(q_a, q_b);
        const bool same_motion =
            std::abs(other.Distance(q_a, q_b) - distance) <= 1e-9 * std::max(1.0, distance);
        if (!same_motion || !RoseAbove(estimate.cost, distance)) return;
        raised.push_back({configs.task_of[key.first], configs.task_of[key.second], q_a, q_b});
      });
  return raised;
}

absl::Status CheckRaisedLegs(SolveState& state) {
  std::vector<roadmap::PairKey> legs;
  for (const ConfigurationLeg& leg : state.raised_elsewhere) {
    const int a = ConfigurationAt(state, leg.task_from, leg.q_from);
    const int b = ConfigurationAt(state, leg.task_to, leg.q_to);
    if (a < 0 || b < 0) continue;
    const roadmap::PairKey key = roadmap::MakePairKey(a, b);
    if (state.edge_costs->Contains(key)) legs.push_back(key);
  }
  if (legs.empty()) return absl::OkStatus();
  state.clock.Next("edge costs");
  return state.edge_costs->CheckLegs(legs, state.stop, state.progress).status();
}

absl::Status CorrelatePairs(SolveState& state, const CorrelationOptions& correlation) {
  state.clock.Next("correlation");
  std::vector<CorrelationTask> tasks;
  for (int t : state.configs.reachable) {
    tasks.push_back({state.problem.tasks[t].X_WK, state.problem.tasks[t].position_only});
  }
  // Each correlated pair holds at least one configuration pair: under a memory limit, more
  // pairs than that many could hold are refused while they are listed, not after.
  const double pair_bytes = 2 * sizeof(int) + state.edge_costs->BytesPerPair() + kPairListBytes;
  CorrelationOptions bounded = correlation;
  const double limit = state.memory.limit_bytes();
  if (limit > 0) {
    bounded.max_pairs = std::max(
        1L, static_cast<long>(std::min(1e15, (limit - state.memory.used_bytes()) / pair_bytes)));
  }
  absl::StatusOr<TaskCorrelation> listed = CorrelateTasks(tasks, bounded);
  if (listed.status().code() == absl::StatusCode::kResourceExhausted) {
    // The budget's own refusal, naming the limit, for one pair more than fits.
    TASKSEQ_RETURN_IF_ERROR(state.memory.Charge(
        static_cast<double>(bounded.max_pairs + 1) * pair_bytes,
        absl::StrCat("correlated task pairs (more than ", bounded.max_pairs, " of them)")));
  }
  TASKSEQ_ASSIGN_OR_RETURN(const TaskCorrelation correlated, std::move(listed));
  state.result.stats.correlated_task_pairs = static_cast<long>(correlated.num_pairs());
  state.correlated_components = correlated.NumComponents();
  state.Report("correlation", 1, 1, kInf,
               absl::StrCat(correlated.num_pairs(), " correlated task pairs"));
  // Charged before the pairs are listed: a wide neighbourhood of big clusters can correlate
  // more configuration pairs than memory holds. Widening re-lists the pairs so far.
  double count = 0.0;
  for (const auto& [i, j] : correlated.Pairs()) {
    count += static_cast<double>(state.clusters[i].size()) *
             static_cast<double>(state.clusters[j].size());
  }
  if (state.configs.home >= 0) count += static_cast<double>(state.configs.qs.size());
  TASKSEQ_RETURN_IF_ERROR(state.memory.Charge(
      (count - state.charged_pairs) * (state.edge_costs->BytesPerPair() + kPairListBytes),
      absl::StrCat("configuration pairs (", static_cast<long>(count), " of them, from ",
                   correlated.num_pairs(), " correlated task pairs)")));
  state.charged_pairs = count;
  state.clock.Next("edge costs");
  TASKSEQ_RETURN_IF_ERROR(state.edge_costs->AddPairs(ConfigurationPairs(state, correlated),
                                                     state.stop, state.progress));
  state.result.stats.configuration_pairs = state.edge_costs->stats().pairs;
  return absl::OkStatus();
}

absl::Status CorrelateConsecutive(SolveState& state, const std::vector<int>& order) {
  state.clock.Next("correlation");
  // Clusters are correlated whole, so one pair tells whether two clusters are; only the
  // consecutive clusters not correlated yet are added and charged.
  std::vector<std::pair<int, int>> fresh;
  double count = 0.0;
  for (size_t k = 0; k < order.size(); ++k) {
    const int i = order[k];
    const int j = order[(k + 1) % order.size()];
    if (state.edge_costs->Contains(
            roadmap::MakePairKey(state.clusters[i].front(), state.clusters[j].front()))) {
      continue;
    }
    fresh.emplace_back(i, j);
    count += static_cast<double>(state.clusters[i].size()) *
             static_cast<double>(state.clusters[j].size());
  }
  TASKSEQ_RETURN_IF_ERROR(
      state.memory.Charge(count * (state.edge_costs->BytesPerPair() + kPairListBytes),
                          absl::StrCat("configuration pairs of consecutive tasks (",
                                       static_cast<long>(count), " of them)")));
  state.charged_pairs += count;
  std::vector<roadmap::PairKey> pairs;
  pairs.reserve(static_cast<size_t>(count));
  for (const auto& [i, j] : fresh) AppendClusterPairs(state, i, j, pairs);
  state.clock.Next("edge costs");
  TASKSEQ_RETURN_IF_ERROR(state.edge_costs->AddPairs(pairs, state.stop, state.progress));
  state.result.stats.configuration_pairs = state.edge_costs->stats().pairs;
  return absl::OkStatus();
}

}  // namespace taskseq::sequencing
