// The paper's planar table, reproduced: both methods over 10 seeds at +-pi and +-2pi (and
// +-2pi with home), from the example jobs. Printed beside the paper's numbers and the
// offline optimum of ../shared/scenarios/README.md.
//   build/bench/planar_bench [--seeds 10]

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "api/job_files.h"
#include "server/job.h"

namespace {

using namespace taskseq;

struct Row {
  std::vector<double> costs;
  std::vector<double> times;
  int reached = 0;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Row Run(const std::string& file, v1::Method method, int seeds) {
  Row row;
  auto proto = api::ReadJobFile(std::string(TASKSEQ_SOURCE_DIR) + "/examples/" + file);
  if (!proto.ok()) {
    std::fprintf(stderr, "%s\n", std::string(proto.status().message()).c_str());
    std::exit(1);
  }
  proto->mutable_options()->set_method(method);
  for (int s = 1; s <= seeds; ++s) {
    proto->mutable_options()->set_seed(s);
    auto job = server::LoadJob(*proto);
    const auto t0 = std::chrono::steady_clock::now();
    auto result = sequencing::Solve(job->problem, job->options);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!result.ok()) {
      std::fprintf(stderr, "%s seed %d: %s\n", file.c_str(), s,
                   std::string(result.status().message()).c_str());
      std::exit(1);
    }
    row.costs.push_back(result->cost);
    row.times.push_back(t);
    row.reached = static_cast<int>(result->stops.size()) - (job->problem.q_home ? 1 : 0);
  }
  return row;
}

void Print(const char* label, const Row& r, const char* paper, const char* best) {
  std::printf("%-30s %8.3f %8.3f %8.3f %6d %8.3f   %-8s %-8s\n", label, Median(r.costs),
              *std::min_element(r.costs.begin(), r.costs.end()),
              *std::max_element(r.costs.begin(), r.costs.end()), r.reached, Median(r.times), paper,
              best);
}

}  // namespace

int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape): a benchmark may abort
  int seeds = 10;
  CLI::App app{"planar_bench: the paper's planar table, ours beside RoboTSP"};
  app.add_option("--seeds", seeds, "Seeds per row (1..N)")->check(CLI::Range(1, 1000));
  CLI11_PARSE(app, argc, argv);
  std::printf(
      "planar RR scenario, %d seeds per row; cost = closed-tour joint path length [rad]\n\n",
      seeds);
  std::printf("%-30s %8s %8s %8s %6s %8s   %-8s %-8s\n", "method, limits", "median", "min", "max",
              "tasks", "time s", "paper", "optimum");
  const Row ours_2pi = Run("planar_rr.json", v1::METHOD_TASKSEQ, seeds);
  const Row base_2pi = Run("planar_rr.json", v1::METHOD_ROBOTSP, seeds);
  const Row ours_pi = Run("planar_rr_pi.json", v1::METHOD_TASKSEQ, seeds);
  const Row base_pi = Run("planar_rr_pi.json", v1::METHOD_ROBOTSP, seeds);
  const Row ours_home = Run("planar_rr_home.json", v1::METHOD_TASKSEQ, seeds);
  const Row base_home = Run("planar_rr_home.json", v1::METHOD_ROBOTSP, seeds);
  Print("taskseq, +-2pi", ours_2pi, "25.309", "18.13");
  Print("RoboTSP, +-2pi", base_2pi, "-", "-");
  Print("taskseq, +-pi", ours_pi, "-", "19.69");
  Print("RoboTSP, +-pi", base_pi, "31.781", "29.60*");
  Print("taskseq, +-2pi, home (1,-1)", ours_home, "-", "19.54");
  Print("RoboTSP, +-2pi, home (1,-1)", base_home, "-", "-");
  std::printf(
      "\nratio taskseq / RoboTSP (medians): +-2pi %.3f, +-pi %.3f, home %.3f; "
      "taskseq +-2pi / RoboTSP +-pi (the paper's comparison) %.3f (paper: %.3f)\n",
      Median(ours_2pi.costs) / Median(base_2pi.costs),
      Median(ours_pi.costs) / Median(base_pi.costs),
      Median(ours_home.costs) / Median(base_home.costs),
      Median(ours_2pi.costs) / Median(base_pi.costs), 25.309 / 31.781);
  std::printf("taskseq +-2pi median is %.2f %% above the optimum 18.13\n",
              100 * (Median(ours_2pi.costs) / 18.13 - 1));
  std::printf(
      "* RoboTSP's reduction with exact geodesics (its own optimum), scenarios/README.md\n");
  return 0;
}
