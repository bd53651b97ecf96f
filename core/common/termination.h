#pragma once

/// @file
/// Termination: when long work (RGG construction, Dijkstra, GTSP search, STOMP) must stop.
/// Copies share state, so one copy handed to a worker is tripped by Cancel() on another.

#include <atomic>
#include <chrono>
#include <memory>
#include <stop_token>

namespace taskseq::common {

/// Why work stopped early; kNone means it ran to completion.
enum class StopReason { kNone, kBudget, kCancelled };

/// A cancellation flag plus an optional steady-clock deadline, cheap to poll.
class Termination {
 public:
  using Clock = std::chrono::steady_clock;

  /// Never stops unless cancelled.
  Termination();

  /// Stops at `deadline`, or when cancelled.
  static Termination AtDeadline(Clock::time_point deadline);

  /// Stops `seconds` from now, or when cancelled. Non-finite or huge values mean no deadline.
  static Termination After(double seconds);

  /// Stops when `token` is stop-requested.
  static Termination FromStopToken(std::stop_token token);

  /// Stops when either `a` or `b` would stop; cancelling the result cancels neither.
  static Termination Any(const Termination& a, const Termination& b);

  /// Trips the shared flag: every copy now reports kCancelled.
  void Cancel() const;

  /// Returns kCancelled if cancelled, kBudget past the deadline, else kNone.
  StopReason Check() const;

  /// True when Check() != kNone.
  bool ShouldStop() const { return Check() != StopReason::kNone; }

  /// Seconds left until the deadline (infinity without one, 0 when past it).
  double SecondsLeft() const;

 private:
  struct State {
    std::atomic<bool> cancelled{false};
    Clock::time_point deadline = Clock::time_point::max();
    std::stop_token token;
    std::shared_ptr<const State> parent_a;
    std::shared_ptr<const State> parent_b;
  };
  static StopReason CheckState(const State& state);
  static Clock::time_point EarliestDeadline(const State& state);

  std::shared_ptr<State> state_;
};

}  // namespace taskseq::common
