#include "server/admission.h"

#include <chrono>

#include "absl/strings/str_cat.h"

namespace taskseq::server {

Admission::Admission(int max_running, int max_queued)
    : max_running_(max_running < 1 ? 1 : max_running),
      max_queued_(max_queued < 0 ? 0 : max_queued) {}

absl::Status Admission::Acquire(const std::function<bool()>& cancelled) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (running_ < max_running_) {
    ++running_;
    return absl::OkStatus();
  }
  if (queued_ >= max_queued_) {
    return absl::ResourceExhaustedError(absl::StrCat("server: ", running_, " solves running and ",
                                                     queued_, " queued (the most it takes)"));
  }
  ++queued_;
  while (running_ >= max_running_) {
    freed_.wait_for(lock, std::chrono::milliseconds(5));
    if (cancelled()) {
      --queued_;
      return absl::CancelledError("solve: cancelled while queued");
    }
  }
  --queued_;
  ++running_;
  return absl::OkStatus();
}

void Admission::Release() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    --running_;
  }
  freed_.notify_one();
}

int Admission::running() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return running_;
}

int Admission::queued() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return queued_;
}

}  // namespace taskseq::server
