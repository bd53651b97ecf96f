#pragma once

/// @file
/// Admission of solves: at most max_running at once; up to max_queued more wait their turn,
/// first come first served; beyond that a request is refused (RESOURCE_EXHAUSTED), so the
/// queue bounds memory.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>

#include "absl/status/status.h"

namespace taskseq::server {

/// A counting gate with a bounded queue. Thread-safe.
class Admission {
 public:
  /// At most `max_running` (>= 1) at once and `max_queued` (>= 0) waiting.
  Admission(int max_running, int max_queued);

  /// Blocks until a slot is free and every earlier waiter has had one. ResourceExhausted
  /// at once when the queue is full; Cancelled when `cancelled()` turns true while waiting
  /// (polled every few ms). When it must wait, `on_queued(position)` is called once first,
  /// without the gate's lock held (1: it runs next).
  absl::Status Acquire(const std::function<bool()>& cancelled,
                       const std::function<void(int position)>& on_queued = {});

  /// Refuses every later Acquire (Unavailable: the server is shutting down); solves running
  /// or already queued go on.
  void Close();
  /// Waits until no solve runs or waits, or `deadline`; false on timeout.
  bool WaitUntilIdle(std::chrono::steady_clock::time_point deadline);

  /// Frees a slot Acquire gave.
  void Release();

  /// Solves holding a slot, and waiting for one.
  int running() const;
  int queued() const;
  /// The bounds it was made with.
  int max_running() const { return max_running_; }
  int max_queued() const { return max_queued_; }

 private:
  const int max_running_;
  const int max_queued_;
  mutable std::mutex mutex_;
  std::condition_variable freed_;
  int running_ = 0;
  std::deque<uint64_t> waiting_;  // tickets, in arrival order
  uint64_t next_ticket_ = 0;
  bool closed_ = false;
};

/// Holds a slot Acquire gave, and frees it when it goes out of scope.
class AdmissionSlot {
 public:
  explicit AdmissionSlot(Admission& admission) : admission_(admission) {}
  ~AdmissionSlot() { admission_.Release(); }
  AdmissionSlot(const AdmissionSlot&) = delete;
  AdmissionSlot& operator=(const AdmissionSlot&) = delete;

 private:
  Admission& admission_;
};

}  // namespace taskseq::server
