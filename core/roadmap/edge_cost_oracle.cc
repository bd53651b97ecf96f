#include "core/roadmap/edge_cost_oracle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/check.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"

namespace taskseq::roadmap {

namespace {

// A roadmap path's waypoints held per eager estimate, and each waypoint's bytes.
constexpr double kPathWaypoints = 12.0;
double WaypointBytes(int dof) {
  return sizeof(Eigen::VectorXd) + 16.0 + dof * sizeof(double) + 2 * sizeof(int);
}

}  // namespace

std::string EdgeCostOracle::tag() const {
  const EdgeCostOptions& o = context_.options;
  // The joint space: a pair's estimate on the torus, or in a window of the limits, is not
  // its estimate within the limits.
  std::string joints;
  for (const kinematics::JointLimit& j : context_.motion->space().joints()) {
    absl::StrAppend(&joints, static_cast<int>(j.type), ":", j.lower, ":", j.upper, ";");
  }
  return absl::StrCat("e", context_.motion->resolution(), "/", o.attach_neighbours, "/",
                      o.attach_radius_factor, "/", o.try_straight, "/", o.shortcut, "/", joints);
}

double EdgeCostOracle::PairListBytes() { return 2.0 * sizeof(Pair); }

double EdgeCostOracle::CheckedEstimateBytes() {
  return 64.0 + sizeof(PairKey) + sizeof(CostEstimate);
}

std::vector<EdgeCostOracle::Pair>::const_iterator EdgeCostOracle::LowerBound(
    const PairKey& key) const {
  return std::lower_bound(pairs_.begin(), pairs_.end(), key,
                          [](const Pair& p, const PairKey& k) { return p.key < k; });
}

bool EdgeCostOracle::Contains(const PairKey& key) const {
  const auto it = LowerBound(key);
  return it != pairs_.end() && it->key == key;
}

const EdgeCostOracle::Pair& EdgeCostOracle::Find(const PairKey& key) const {
  const auto it = LowerBound(key);
  TASKSEQ_DEMAND(it != pairs_.end() && it->key == key);  // an added pair
  return *it;
}

EdgeCostOracle::Pair& EdgeCostOracle::Find(const PairKey& key) {
  return const_cast<Pair&>(std::as_const(*this).Find(key));
}

std::vector<PairKey> EdgeCostOracle::NewPairs(const std::vector<PairKey>& pairs) const {
  std::vector<PairKey> fresh = pairs;
  std::sort(fresh.begin(), fresh.end());
  fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
  // Both sorted: one merge-like pass drops the pairs already added.
  std::vector<PairKey> out;
  auto known = pairs_.begin();
  for (const PairKey& key : fresh) {
    while (known != pairs_.end() && known->key < key) ++known;
    if (known == pairs_.end() || known->key != key) out.push_back(key);
  }
  return out;
}

absl::Status EdgeCostOracle::Estimate(const std::vector<PairKey>& pairs,
                                      const common::Termination& stop,
                                      const common::ProgressSink& progress) {
  const std::vector<Eigen::VectorXd>& qs = *context_.configs;
  const std::string cache_tag = tag();
  std::vector<PairKey> todo;
  for (const PairKey& key : pairs) {
    auto known = context_.cache == nullptr
                     ? std::nullopt
                     : context_.cache->FindEstimate(qs[key.first], qs[key.second], cache_tag);
    if (!known) {
      todo.push_back(key);
      continue;
    }
    Store(key, *std::move(known));
  }
  auto costs = EstimateEdgeCosts(*context_.roadmap, *context_.motion, qs, todo, context_.options,
                                 stop, progress);
  if (!costs.ok()) return costs.status();
  const bool complete = !stop.ShouldStop();
  for (size_t p = 0; p < todo.size(); ++p) {
    if (context_.cache != nullptr && complete) {
      context_.cache->PutEstimate(qs[todo[p].first], qs[todo[p].second], cache_tag,
                                  costs->estimates[p]);
    }
    Store(todo[p], std::move(costs->estimates[p]));
  }
  stats_.legs_checked += static_cast<long>(pairs.size());
  return common::StopStatus(stop, "edge costs");
}

void EdgeCostOracle::Store(const PairKey& key, CostEstimate estimate) {
  Find(key).cost = estimate.cost;
  if (checked_.insert_or_assign(key, std::move(estimate)).second) --num_unchecked_;
}

absl::StatusOr<bool> EdgeCostOracle::CheckLegs(const std::vector<PairKey>& legs,
                                               const common::Termination& stop,
                                               const common::ProgressSink& progress) {
  std::vector<PairKey> todo;
  for (const PairKey& key : legs) {
    if (!IsChecked(key)) todo.push_back(key);
  }
  std::sort(todo.begin(), todo.end());
  todo.erase(std::unique(todo.begin(), todo.end()), todo.end());
  if (!todo.empty()) {
    const absl::Status status = Estimate(todo, stop, progress);
    if (!status.ok()) return status;
  }
  return std::all_of(legs.begin(), legs.end(),
                     [&](const PairKey& key) { return std::isfinite(cost(key)); });
}

absl::Status EagerEdgeCosts::AddPairs(const std::vector<PairKey>& pairs,
                                      const common::Termination& stop,
                                      const common::ProgressSink& progress) {
  const std::vector<PairKey> fresh = NewPairs(pairs);
  TASKSEQ_RETURN_IF_ERROR(AddUnchecked(
      fresh, [](const PairKey&) { return std::numeric_limits<double>::infinity(); }, stop));
  return Estimate(fresh, stop, progress);
}

double EagerEdgeCosts::BytesPerPair() const {
  return PairListBytes() + CheckedEstimateBytes() +
         kPathWaypoints * WaypointBytes(context_.motion->space().dof());
}

absl::Status LazyEdgeCosts::AddPairs(const std::vector<PairKey>& pairs,
                                     const common::Termination& stop,
                                     const common::ProgressSink& /*progress*/) {
  TASKSEQ_RETURN_IF_ERROR(common::StopStatus(stop, "edge costs"));
  const std::vector<Eigen::VectorXd>& qs = *context_.configs;
  const kinematics::JointSpace& space = context_.motion->space();
  return AddUnchecked(
      NewPairs(pairs),
      [&](const PairKey& key) { return space.Distance(qs[key.first], qs[key.second]); }, stop);
}

// Checked pairs are few (a tour's legs and their re-solves'): they are not charged per pair.
double LazyEdgeCosts::BytesPerPair() const { return PairListBytes(); }

}  // namespace taskseq::roadmap
