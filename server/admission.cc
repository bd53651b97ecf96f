#include "server/admission.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"

namespace taskseq::server {

Admission::Admission(int max_running, int max_queued)
    : max_running_(max_running < 1 ? 1 : max_running),
      max_queued_(max_queued < 0 ? 0 : max_queued) {}

absl::Status Admission::Acquire(const std::function<bool()>& cancelled,
                                const std::function<void(int position)>& on_queued) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (closed_) return absl::UnavailableError("server: shutting down; send the request again");
  if (running_ < max_running_ && waiting_.empty()) {
    ++running_;
    return absl::OkStatus();
  }
  if (static_cast<int>(waiting_.size()) >= max_queued_) {
    return absl::ResourceExhaustedError(
        absl::StrCat("server: ", running_, " solves running and ", waiting_.size(),
                     " queued (the most it takes: --max-concurrent, --max-queue)"));
  }
  const uint64_t ticket = next_ticket_++;
  waiting_.push_back(ticket);
  if (on_queued) {
    const int position = static_cast<int>(waiting_.size());
    lock.unlock();
    on_queued(position);
    lock.lock();
  }
  const auto leave = [&] {
    waiting_.erase(std::find(waiting_.begin(), waiting_.end(), ticket));
    // The next in line may be this one's successor: let it look.
    freed_.notify_all();
  };
  while (running_ >= max_running_ || waiting_.front() != ticket) {
    freed_.wait_for(lock, std::chrono::milliseconds(5));
    if (cancelled()) {
      leave();
      return absl::CancelledError("solve: cancelled while queued");
    }
  }
  leave();
  ++running_;
  return absl::OkStatus();
}

void Admission::Release() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    --running_;
  }
  // Every waiter looks; only the first in line takes the slot.
  freed_.notify_all();
}

void Admission::Close() {
  const std::lock_guard<std::mutex> lock(mutex_);
  closed_ = true;
}

bool Admission::WaitUntilIdle(std::chrono::steady_clock::time_point deadline) {
  std::unique_lock<std::mutex> lock(mutex_);
  // Release and a waiter leaving both notify freed_.
  return freed_.wait_until(lock, deadline, [&] { return running_ == 0 && waiting_.empty(); });
}

int Admission::running() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return running_;
}

int Admission::queued() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(waiting_.size());
}

}  // namespace taskseq::server
