#include "core/common/termination.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace taskseq::common {

Termination::Termination() : state_(std::make_shared<State>()) {}

Termination Termination::AtDeadline(Clock::time_point deadline) {
  Termination t;
  t.state_->deadline = deadline;
  return t;
}

Termination Termination::After(double seconds) {
  // Beyond about 30 years a deadline is no deadline, and the duration would overflow.
  if (!std::isfinite(seconds) || seconds > 1e9) return Termination();
  const auto delta = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(std::max(0.0, seconds)));
  return AtDeadline(Clock::now() + delta);
}

Termination Termination::FromStopToken(std::stop_token token) {
  Termination t;
  t.state_->token = std::move(token);
  return t;
}

Termination Termination::Any(const Termination& a, const Termination& b) {
  Termination t;
  t.state_->parent_a = a.state_;
  t.state_->parent_b = b.state_;
  return t;
}

void Termination::Cancel() const { state_->cancelled.store(true, std::memory_order_relaxed); }

StopReason Termination::CheckState(const State& state) {
  if (state.cancelled.load(std::memory_order_relaxed) || state.token.stop_requested()) {
    return StopReason::kCancelled;
  }
  StopReason reason = StopReason::kNone;
  for (const auto* parent : {state.parent_a.get(), state.parent_b.get()}) {
    if (parent == nullptr) continue;
    const StopReason r = CheckState(*parent);
    if (r == StopReason::kCancelled) return r;
    if (r == StopReason::kBudget) reason = r;
  }
  if (reason == StopReason::kNone && state.deadline != Clock::time_point::max() &&
      Clock::now() >= state.deadline) {
    reason = StopReason::kBudget;
  }
  return reason;
}

StopReason Termination::Check() const { return CheckState(*state_); }

Termination::Clock::time_point Termination::EarliestDeadline(const State& state) {
  Clock::time_point earliest = state.deadline;
  for (const auto* parent : {state.parent_a.get(), state.parent_b.get()}) {
    if (parent != nullptr) earliest = std::min(earliest, EarliestDeadline(*parent));
  }
  return earliest;
}

double Termination::SecondsLeft() const {
  const Clock::time_point deadline = EarliestDeadline(*state_);
  if (deadline == Clock::time_point::max()) return std::numeric_limits<double>::infinity();
  const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
  return std::max(0.0, left);
}

}  // namespace taskseq::common
