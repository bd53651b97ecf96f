#pragma once

/// @file
/// The edge-cost seam of step 2: what the GTSP is told a configuration pair costs, and how a
/// tour's legs are confirmed. Eager costs estimate every pair on the roadmap before the GTSP
/// (the seed paper); lazy costs start every pair at its joint distance, a lower bound, and
/// estimate only the legs a tour uses. The pipeline sees only this interface.

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include "absl/status/statusor.h"

#include "core/collision/motion_checker.h"
#include "core/common/progress.h"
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

  /// True when the pair's cost is its roadmap estimate, not a bound.
  bool IsChecked(const PairKey& key) const { return unchecked_.count(key) == 0; }

  /// Pairs still at their lower bound.
  long num_unchecked() const { return static_cast<long>(unchecked_.size()); }

  /// The estimate of an added pair.
  const CostEstimate& estimate(const PairKey& key) const { return estimates_.at(key); }

  /// Every added pair and its estimate, by key.
  const std::map<PairKey, CostEstimate>& estimates() const { return estimates_; }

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

  /// Bytes of a stored estimate: its map node and key.
  static double StoredEstimateBytes();

  EdgeCostContext context_;
  std::map<PairKey, CostEstimate> estimates_;
  std::set<PairKey> unchecked_;
  EdgeCostOracleStats stats_;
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
