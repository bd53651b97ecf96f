#pragma once

/// @file
/// What solves in one cell learned about legs between configurations: edge-cost estimates
/// (step 2) and refined paths (step 4), kept across solves. A server keeps one per
/// workspace, beside its roadmap, so a warm solve skips the work a cold one did. Keys hold
/// the exact configurations and a tag of everything else the value depends on (options,
/// seeds), so a hit returns what recomputing would. Thread-safe.

#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/refine/leg_refiner.h"
#include "core/roadmap/edge_cost_oracle.h"
#include "core/roadmap/edge_costs.h"

namespace taskseq::sequencing {

using refine::RefinedLeg;

/// Estimates and refined legs by exact configurations.
class LegCache final : public roadmap::EstimateCache {
 public:
  /// Past `max_bytes` the cache is emptied (a cell's legs are re-learned, never wrong).
  explicit LegCache(size_t max_bytes = size_t{256} << 20) : max_bytes_(max_bytes) {}

  /// The estimate for the pair (a, b) under `tag`, if one was stored.
  std::optional<roadmap::CostEstimate> FindEstimate(const Eigen::VectorXd& a,
                                                    const Eigen::VectorXd& b,
                                                    const std::string& tag) const override;
  /// Stores the estimate for (a, b) under `tag`; the first one stored stays.
  void PutEstimate(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const std::string& tag,
                   const roadmap::CostEstimate& estimate) override;

  /// The refined leg a -> b under `tag` (which must hold its seed), if one was stored.
  std::optional<RefinedLeg> FindRefined(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                        const std::string& tag) const;
  /// Stores a refined leg; the first one stored stays.
  void PutRefined(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const std::string& tag,
                  const RefinedLeg& leg);

  /// Entries held.
  size_t size() const;
  /// Memory held, roughly [bytes].
  size_t memory_bytes() const;
  /// Lookups that found, and did not find, an entry.
  long hits() const;
  long misses() const;

 private:
  static std::string Key(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                         const std::string& tag);
  void MakeRoomLocked(size_t bytes);
  template <typename Value>
  std::optional<Value> FindLocked(const std::map<std::string, Value>& map,
                                  const std::string& key) const;

  const size_t max_bytes_;
  mutable std::mutex mutex_;
  std::map<std::string, roadmap::CostEstimate> estimates_;
  std::map<std::string, RefinedLeg> refined_;
  size_t bytes_ = 0;
  mutable long hits_ = 0;
  mutable long misses_ = 0;
};

}  // namespace taskseq::sequencing
