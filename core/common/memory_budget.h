#pragma once

/// @file
/// MemoryBudget: a job's memory allowance. A solve charges its large structures (roadmap,
/// configurations, configuration pairs, GTSP matrices) before it builds them, so a job too
/// big for its allowance fails with ResourceExhausted instead of the process dying out of
/// memory. Charges are estimates (bytes per element times counts), not measurements.

#include <string_view>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace taskseq::common {

/// A running total of estimated bytes against a limit. Not thread-safe: one per solve.
class MemoryBudget {
 public:
  /// No limit; charges are still counted.
  MemoryBudget() = default;

  /// At most `limit_bytes`; 0 means no limit.
  explicit MemoryBudget(double limit_bytes) : limit_bytes_(limit_bytes) {}

  /// Adds `bytes` for `what` (e.g. "configurations (IK solutions and their 2pi copies)").
  /// ResourceExhausted naming `what`, the estimate and the limit, with nothing added, when
  /// the total would pass the limit.
  absl::Status Charge(double bytes, std::string_view what);

  /// Gives back bytes charged before (a structure that was freed).
  void Release(double bytes);

  /// Bytes charged and not released.
  double used_bytes() const { return used_bytes_; }

  /// The most used_bytes() has been.
  double peak_bytes() const { return peak_bytes_; }

  /// The limit [bytes]; 0: none.
  double limit_bytes() const { return limit_bytes_; }

 private:
  double limit_bytes_ = 0.0;
  double used_bytes_ = 0.0;
  double peak_bytes_ = 0.0;
};

/// A charge that is given back when it goes out of scope (a transient structure's).
class ScopedCharge {
 public:
  /// No charge.
  ScopedCharge() = default;
  /// Charges `bytes` for `what` to `memory`, which must outlive the result.
  static absl::StatusOr<ScopedCharge> Make(MemoryBudget& memory, double bytes,
                                           std::string_view what);
  ScopedCharge(ScopedCharge&& other) noexcept
      : memory_(std::exchange(other.memory_, nullptr)), bytes_(other.bytes_) {}
  ScopedCharge& operator=(ScopedCharge&& other) noexcept;
  ScopedCharge(const ScopedCharge&) = delete;
  ScopedCharge& operator=(const ScopedCharge&) = delete;
  ~ScopedCharge();

 private:
  ScopedCharge(MemoryBudget& memory, double bytes) : memory_(&memory), bytes_(bytes) {}
  MemoryBudget* memory_ = nullptr;
  double bytes_ = 0.0;
};

}  // namespace taskseq::common
