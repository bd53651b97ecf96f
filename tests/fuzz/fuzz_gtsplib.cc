// libFuzzer target: GTSP-LIB problem and tour files; a small problem that parses is also
// solved briefly, so the solver meets whatever a file can say (missing edges, odd sets).
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "core/gtsp/gtsplib_io.h"
#include "core/gtsp/solver.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream problem_text(text);
  auto problem = taskseq::gtsp::ReadGtsplib(problem_text, "fuzz");
  if (problem.ok() && problem->instance.num_vertices() <= 64) {
    taskseq::gtsp::GtspOptions options;
    options.max_iterations = 200;
    options.cold_trials = 1;
    options.num_threads = 1;
    options.time_limit_s = 1.0;
    (void)taskseq::gtsp::SolveGtsp(problem->instance, options);
  }
  std::istringstream tour_text(text);
  (void)taskseq::gtsp::ReadGtspTour(tour_text, "fuzz");
  return 0;
}
