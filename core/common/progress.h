#pragma once

/// @file
/// Progress reporting: a cheap callback, callable from any thread, with typed events.

#include <functional>
#include <limits>
#include <string>
#include <utility>

namespace taskseq::common {

/// One progress report from a long stage.
struct ProgressEvent {
  std::string stage;   ///< e.g. "correlation", "roadmap", "gtsp", "refine".
  double done = 0.0;   ///< Work done, in units of `total`.
  double total = 1.0;  ///< Total work; done / total is the fraction.
  double best_cost = std::numeric_limits<double>::infinity();  ///< Best cost so far [rad].
  std::string message;                                         ///< Free text for a human.
  /// The solve's pass this stage runs in, of how many: a torus solve makes two (the window
  /// inside the limits, then the torus), each running the stages from ik.
  int pass = 1;
  int passes = 1;
};

/// Receives progress events. An empty function is a valid sink that drops them.
using ProgressSink = std::function<void(const ProgressEvent&)>;

/// A sink that marks each event as run in `pass` of `passes`, then forwards it to `sink`.
inline ProgressSink InPass(ProgressSink sink, int pass, int passes) {
  if (!sink) return sink;
  return [sink = std::move(sink), pass, passes](const ProgressEvent& event) {
    ProgressEvent marked = event;
    marked.pass = pass;
    marked.passes = passes;
    sink(marked);
  };
}

/// Calls `sink` if it is set.
inline void Report(const ProgressSink& sink, const ProgressEvent& event) {
  if (sink) sink(event);
}

}  // namespace taskseq::common
