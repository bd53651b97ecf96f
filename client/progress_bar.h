#pragma once

/// @file
/// Progress on the terminal: a redrawn bar with stage and best cost on a TTY, plain lines
/// (one per stage change, throttled) otherwise.

#include <chrono>
#include <mutex>
#include <string>

#include "core/common/progress.h"

namespace taskseq::client {

/// Thread-safe progress printer on stderr.
class ProgressBar {
 public:
  /// `tty`: redraw one line in place; otherwise print lines.
  explicit ProgressBar(bool tty) : tty_(tty) {}
  ~ProgressBar() { Finish(); }

  /// Shows an event.
  void Update(const common::ProgressEvent& event);

  /// Ends the bar's line.
  void Finish();

 private:
  bool tty_;
  std::mutex mutex_;
  std::string stage_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace taskseq::client
