#include "client/solve_command.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/job.h"
#include "client/progress_bar.h"
#include "client/svg_plot.h"

namespace taskseq::client {

namespace {

struct SolveArgs {
  std::string job;
  std::string out;
  std::string svg;
  std::string method;
  uint64_t seed = 0;
};

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "taskseq solve: %s\n", message.c_str());
  return code;
}

int RunSolve(const SolveArgs& args) {
  auto proto = ReadJobFile(args.job);
  if (!proto.ok()) return Fail(2, std::string(proto.status().message()));
  if (args.method == "robotsp") proto->mutable_options()->set_method(v1::METHOD_ROBOTSP);
  if (args.method == "taskseq") proto->mutable_options()->set_method(v1::METHOD_TASKSEQ);
  if (args.seed != 0) proto->mutable_options()->set_seed(args.seed);
  auto job = LoadJob(*proto, std::filesystem::path(args.job).parent_path());
  if (!job.ok()) return Fail(2, absl::StrCat(args.job, ": ", job.status().message()));

  for (const std::string& note : job->notes) std::fprintf(stderr, "taskseq: %s\n", note.c_str());
  ProgressBar bar(isatty(STDERR_FILENO) != 0);
  auto result = sequencing::Solve(job->problem, job->options, {}, bar.Sink());
  bar.Finish();
  if (!result.ok()) return Fail(1, std::string(result.status().message()));

  if (!args.out.empty()) {
    std::ofstream out(args.out);
    out << ResultToJson(*job, *result) << "\n";
    if (!out) return Fail(2, "--out " + args.out + ": cannot write the file");
  }
  if (!args.svg.empty()) {
    std::ofstream svg(args.svg);
    svg << PlotSvg(*job, *result);
    if (!svg) return Fail(2, "--svg " + args.svg + ": cannot write the file");
  }
  const int reached = static_cast<int>(result->stops.size()) - (job->problem.q_home ? 1 : 0);
  std::printf("%s (%s): %d of %zu tasks reached, %zu unreachable; cost %.4f rad over %zu legs\n",
              job->name.c_str(),
              job->options.method == sequencing::Method::kRoboTsp ? "robotsp" : "taskseq", reached,
              job->problem.tasks.size(), result->unreachable.size(), result->cost,
              result->legs.size());
  for (const auto& u : result->unreachable) {
    std::printf("  unreachable %s: %s\n", u.task_id.c_str(), u.reason.c_str());
  }
  double total = 0.0;
  std::string stages;
  for (const auto& t : result->timings) {
    total += t.seconds;
    stages += absl::StrFormat(" %s %.3f", t.stage, t.seconds);
  }
  std::printf("time %.3f s:%s\n", total, stages.c_str());
  return 0;
}

}  // namespace

void AddSolveCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* cmd = app.add_subcommand("solve", "Solve a sequencing job (JSON)");
  cmd->add_option("job", args->job, "Job file: a taskseq.v1.SolveJob in JSON")->required();
  cmd->add_option("--out", args->out, "Write the result as JSON");
  cmd->add_option("--svg", args->svg, "Write a plot as SVG");
  cmd->add_option("--method", args->method, "taskseq or robotsp (default: the job's)")
      ->check(CLI::IsMember({"taskseq", "robotsp"}));
  cmd->add_option("--seed", args->seed, "Random seed (default: the job's)");
  cmd->callback([args, &exit_code] { exit_code = RunSolve(*args); });
}

}  // namespace taskseq::client
