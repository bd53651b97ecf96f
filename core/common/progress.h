#pragma once

/// @file
/// Progress reporting: a cheap callback, callable from any thread, with typed events.

#include <functional>
#include <limits>
#include <string>

namespace taskseq::common {

/// One progress report from a long stage.
struct ProgressEvent {
  std::string stage;   ///< e.g. "correlation", "roadmap", "gtsp", "refine".
  double done = 0.0;   ///< Work done, in units of `total`.
  double total = 1.0;  ///< Total work; done / total is the fraction.
  double best_cost = std::numeric_limits<double>::infinity();  ///< Best cost so far [rad].
  std::string message;                                         ///< Free text for a human.
};

/// Receives progress events. An empty function is a valid sink that drops them.
using ProgressSink = std::function<void(const ProgressEvent&)>;

/// Calls `sink` if it is set.
inline void Report(const ProgressSink& sink, const ProgressEvent& event) {
  if (sink) sink(event);
}

}  // namespace taskseq::common
