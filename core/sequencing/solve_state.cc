#include "core/sequencing/solve_state.h"

#include <algorithm>

namespace taskseq::sequencing {

refine::LegRefineOptions RefineOptionsOf(const SequencingOptions& options) {
  refine::LegRefineOptions o;
  o.shortcut = options.shortcut;
  o.stomp = options.stomp;
  o.smooth = options.smooth;
  o.fresh_plan_iterations = options.fresh_plan_iterations;
  o.fresh_plan_resolution = options.resolution;  // the roadmap's: a candidate, checked finely
  return o;
}

void StageClock::Next(const std::string& stage) {
  const auto now = std::chrono::steady_clock::now();
  if (!current_.empty()) {
    AddStageTime(timings_, current_, std::chrono::duration<double>(now - start_).count());
  }
  current_ = stage;
  start_ = now;
}

std::vector<roadmap::PairKey> LegKeys(const std::vector<int>& tour) {
  std::vector<roadmap::PairKey> keys;
  if (tour.size() < 2) return keys;
  for (size_t i = 0; i < tour.size(); ++i) {
    keys.push_back(roadmap::MakePairKey(tour[i], tour[(i + 1) % tour.size()]));
  }
  return keys;
}

SolveState::SolveState(const Problem& problem, const SequencingOptions& options,
                       const common::Termination& stop, common::ProgressSink progress)
    : problem(problem),
      options(options),
      stop(stop),
      progress(std::move(progress)),
      space(problem.cell->joint_space()),
      memory(options.memory_limit_bytes),
      clock(result.timings),
      checks_at_start(problem.cell->checker().num_checks()),
      roadmap(problem.roadmap),
      motion(space, problem.cell->checker(), options.resolution),
      fine(space, problem.cell->checker(), options.validation_resolution),
      refiner(fine, RefineOptionsOf(options)) {}

void SolveState::Report(const std::string& stage, double done, double total, double best,
                        const std::string& message) const {
  common::Report(progress, {stage, done, total, best, message});
}

}  // namespace taskseq::sequencing
