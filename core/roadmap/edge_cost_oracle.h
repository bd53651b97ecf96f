#pragma once

/// @file
/// The edge-cost seam of step 2: what the GTSP is told a configuration pair costs, and how a
/// tour's legs are confirmed. Eager costs estimate every pair on the roadmap before the GTSP
/// (the seed paper); lazy costs start every pair at its joint distance, a lower bound, and
/// estimate only the legs a tour uses. The pipeline sees only this interface.

#include <algorithm>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include "absl/status/statusor.h"

#include "core/collision/motion_checker.h"
#include "core/common/progress.h"
#include "core/common/stop_status.h"
#include "core/common/termination.h"
#include "core/roadmap/edge_costs.h"
#include "core/roadmap/roadmap.h"

namespace taskseq::roadmap {

/// An unordered configuration pair as (smaller index, larger index).
using PairKey = std::pair<int, int>;

/// The key of the pair (a, b).
inline PairKey MakePairKey(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

/// Estimates learned by earlier solves, by exact configurations and a tag of everything
/// else they depend on (a server keeps one per workspace). Thread-safe.
class EstimateCache {
 public:
  virtual ~EstimateCache() = default;
  /// The estimate stored for (a, b) under `tag`, if any.
  virtual std::optional<CostEstimate> FindEstimate(const Eigen::VectorXd& a,
                                                   const Eigen::VectorXd& b,
                                                   const std::string& tag) const = 0;
  /// Stores the estimate for (a, b) under `tag`.
  virtual void PutEstimate(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                           const std::string& tag, const CostEstimate& estimate) = 0;
};

/// What an oracle estimates with. Not owning: everything must outlive the oracle.
struct EdgeCostContext {
  const Roadmap* roadmap = nullptr;
  const collision::MotionChecker* motion = nullptr;  ///< At the estimation resolution.
  const std::vector<Eigen::VectorXd>* configs = nullptr;
  EdgeCostOptions options;
  EstimateCache* cache = nullptr;  ///< Null: none.
};

/// Counters of one oracle.
struct EdgeCostOracleStats {
  long pairs = 0;         ///< Pairs added.
  long legs_checked = 0;  ///< Pairs estimated on the roadmap (eager: all of them).
};

/// Costs of configuration pairs, and the confirmation of a tour's legs.
class EdgeCostOracle {
 public:
  virtual ~EdgeCostOracle() = default;

  /// Adds `pairs` (known ones are skipped). Cancelled or DeadlineExceeded when `stop` trips.
  virtual absl::Status AddPairs(const std::vector<PairKey>& pairs, const common::Termination& stop,
                                const common::ProgressSink& progress) = 0;

  /// Estimated memory per pair this oracle holds [bytes], for the solve's MemoryBudget.
  virtual double BytesPerPair() const = 0;

  /// Estimates every leg of `legs` not yet checked; true when every one has a finite cost.
  /// Legs must have been added.
  absl::StatusOr<bool> CheckLegs(const std::vector<PairKey>& legs, const common::Termination& stop,
                                 const common::ProgressSink& progress);

  /// True when the pair has been added.
  bool Contains(const PairKey& key) const;

  /// True when the pair's cost is its roadmap estimate, not a bound. The pair must be added.
  bool IsChecked(const PairKey& key) const { return checked_.count(key) > 0; }

  /// Pairs still at their lower bound.
  long num_unchecked() const { return num_unchecked_; }

  /// The cost of an added pair: its estimate, or its lower bound while unchecked [rad].
  double cost(const PairKey& key) const { return Find(key).cost; }

  /// The estimate of a checked pair, with its path (see IsChecked).
  const CostEstimate& estimate(const PairKey& key) const { return checked_.at(key); }

  /// Calls visit(key, cost) for every added pair, by key.
  template <typename Visit>
  void ForEachPair(Visit&& visit) const {
    for (const Pair& p : pairs_) visit(p.key, p.cost);
  }

  /// Calls visit(key, estimate) for every checked pair, by key.
  template <typename Visit>
  void ForEachChecked(Visit&& visit) const {
    for (const auto& [key, estimate] : checked_) visit(key, estimate);
  }

  /// The tag of everything but the two configurations an estimate depends on.
  std::string tag() const;

  const EdgeCostOracleStats& stats() const { return stats_; }

 protected:
  explicit EdgeCostOracle(const EdgeCostContext& context) : context_(context) {}

  /// Estimates `pairs` on the roadmap (from the cache where it has them) and stores them.
  absl::Status Estimate(const std::vector<PairKey>& pairs, const common::Termination& stop,
                        const common::ProgressSink& progress);

  /// The pairs of `pairs` not yet added, each once, sorted.
  std::vector<PairKey> NewPairs(const std::vector<PairKey>& pairs) const;

  /// Stores a pair's roadmap estimate: the pair is checked.
  void Store(const PairKey& key, CostEstimate estimate);

  /// Adds `fresh` (sorted, none added yet) unchecked, at the costs `bound` gives. Millions
  /// take a few hundred milliseconds, so `stop` is polled; when it stops, none are added.
  template <typename Bound>
  absl::Status AddUnchecked(const std::vector<PairKey>& fresh, Bound&& bound,
                            const common::Termination& stop) {
    constexpr size_t kPollEvery = size_t{1} << 15;
    const auto old_size = static_cast<std::ptrdiff_t>(pairs_.size());
    pairs_.reserve(pairs_.size() + fresh.size());
    for (size_t i = 0; i < fresh.size(); ++i) {
      if (i % kPollEvery == 0 && stop.ShouldStop()) {
        pairs_.resize(static_cast<size_t>(old_size));
        return common::StopStatus(stop, "edge costs");
      }
      pairs_.push_back({fresh[i], bound(fresh[i])});
    }
    std::inplace_merge(pairs_.begin(), pairs_.begin() + old_size, pairs_.end(),
                       [](const Pair& a, const Pair& b) { return a.key < b.key; });
    num_unchecked_ += static_cast<long>(fresh.size());
    stats_.pairs += static_cast<long>(fresh.size());
    return absl::OkStatus();
  }

  /// Bytes a pair holds in the sorted list (its entry, and its copy while the list grows).
  static double PairListBytes();

  /// Bytes of a checked pair's estimate without its path: its map node and key.
  static double CheckedEstimateBytes();

  EdgeCostContext context_;
  EdgeCostOracleStats stats_;

 private:
  // Every added pair, by key: a flat list, since a lazy solve holds millions of pairs and
  // checks a few thousand of them (those are in checked_).
  struct Pair {
    PairKey key;
    double cost;
  };
  std::vector<Pair>::const_iterator LowerBound(const PairKey& key) const;
  const Pair& Find(const PairKey& key) const;
  Pair& Find(const PairKey& key);

  std::vector<Pair> pairs_;
  long num_unchecked_ = 0;
  std::map<PairKey, CostEstimate> checked_;  // with their paths
};

/// Every pair estimated on the roadmap when it is added.
class EagerEdgeCosts final : public EdgeCostOracle {
 public:
  explicit EagerEdgeCosts(const EdgeCostContext& context) : EdgeCostOracle(context) {}
  absl::Status AddPairs(const std::vector<PairKey>& pairs, const common::Termination& stop,
                        const common::ProgressSink& progress) override;
  double BytesPerPair() const override;
};

/// Every pair at its joint distance (a lower bound) until a tour's leg checks it.
class LazyEdgeCosts final : public EdgeCostOracle {
 public:
  explicit LazyEdgeCosts(const EdgeCostContext& context) : EdgeCostOracle(context) {}
  absl::Status AddPairs(const std::vector<PairKey>& pairs, const common::Termination& stop,
                        const common::ProgressSink& progress) override;
  double BytesPerPair() const override;
};

}  // namespace taskseq::roadmap
