#include "client/progress_bar.h"

#include <cmath>
#include <cstdio>

namespace taskseq::client {

void ProgressBar::Update(const common::ProgressEvent& event) {
  std::lock_guard lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  const bool new_stage = event.stage != stage_;
  if (!new_stage && now - last_ < std::chrono::milliseconds(tty_ ? 80 : 1000)) return;
  last_ = now;
  stage_ = event.stage;
  const double fraction = event.total > 0 ? std::clamp(event.done / event.total, 0.0, 1.0) : 0.0;
  char best[32] = "";
  if (std::isfinite(event.best_cost))
    std::snprintf(best, sizeof(best), "  best %.3f", event.best_cost);
  if (tty_) {
    const int width = 30;
    const int filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r\033[K%-11s [%.*s%*s] %3.0f%%%s  %s", event.stage.c_str(), filled,
                 "##############################", width - filled, "", 100 * fraction, best,
                 event.message.substr(0, 40).c_str());
    drawn_ = true;
  } else if (new_stage || !event.message.empty()) {
    std::fprintf(stderr, "%s: %3.0f%%%s %s\n", event.stage.c_str(), 100 * fraction, best,
                 event.message.c_str());
  }
  std::fflush(stderr);
}

void ProgressBar::Finish() {
  std::lock_guard lock(mutex_);
  if (tty_ && drawn_) std::fprintf(stderr, "\r\033[K");
  drawn_ = false;
}

}  // namespace taskseq::client
