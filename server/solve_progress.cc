#include "server/solve_progress.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

namespace taskseq::server {

namespace {

// Each stage's band of a pass, in the method's order.
struct StageBand {
  std::string_view stage;
  double begin;
  double end;
};
constexpr std::array<StageBand, 8> kBands = {{
    {"roadmap", 0.00, 0.20},
    {"ik", 0.20, 0.25},
    {"correlation", 0.25, 0.30},
    {"edge costs", 0.30, 0.60},
    {"gtsp", 0.60, 0.85},
    {"refine", 0.85, 0.95},
    {"lift", 0.95, 0.97},
    {"confirm", 0.97, 1.00},
}};

const StageBand* BandOf(std::string_view stage) {
  const auto it = std::find_if(kBands.begin(), kBands.end(),
                               [&](const StageBand& b) { return b.stage == stage; });
  return it == kBands.end() ? nullptr : &*it;
}

}  // namespace

v1::Progress SolveProgress::Next(const common::ProgressEvent& event) {
  v1::Progress p;
  p.set_stage(event.stage);
  const double fraction = event.total > 0 && std::isfinite(event.done / event.total)
                              ? std::clamp(event.done / event.total, 0.0, 1.0)
                              : 0.0;
  p.set_fraction(fraction);
  p.set_message(event.message);
  p.set_revision(revision_);

  const std::lock_guard<std::mutex> lock(mutex_);
  if (event.stage == "done") {
    overall_ = 1.0;
  } else if (const StageBand* band = BandOf(event.stage)) {
    // Passes share the whole equally; within one, a stage that comes again (GTSP after lazy
    // edge checks, a confirmation round) holds the fraction where it was.
    const int passes = std::max(1, event.passes);
    const int pass = std::clamp(event.pass, 1, passes);
    const double at = band->begin + fraction * (band->end - band->begin);
    overall_ = std::max(overall_, (pass - 1 + at) / passes);
  }
  p.set_overall(overall_);
  if (std::isfinite(event.best_cost)) best_cost_ = event.best_cost;
  if (best_cost_) p.set_best_cost(*best_cost_);
  return p;
}

}  // namespace taskseq::server
