#include "client/solve_command.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <system_error>
#include <utility>

#include <google/protobuf/util/json_util.h>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "api/field_paths.h"
#include "api/job_files.h"
#include "client/connection_flags.h"
#include "client/progress_bar.h"
#include "client/svg_plot.h"
#include "client/tour_html.h"
#include "server/job.h"

namespace taskseq::client {

namespace {

struct SolveArgs {
  std::string job;
  std::string out;
  std::string svg;
  std::string html;
  std::string method;
  uint64_t seed = 0;
  double timeout_s = 0;
  ConnectionFlags connection;
};

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "taskseq solve: %s\n", message.c_str());
  return code;
}

// RESULT.json: the result message in the protobuf JSON mapping, as job files are, every
// field printed (a client reads one schema, planner.proto's, over gRPC or from the file).
std::string ResultJson(const v1::SolveResult& r) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  std::string json;
  // Printing a message it built itself cannot fail.
  (void)google::protobuf::util::MessageToJsonString(r, &json, options);
  return json;
}

// A file the CLI could not write is found before the solve rather than after it: "" when
// `path` (given with `flag`) can be written, else why not.
std::string WhyNotWritable(const std::string& flag, const std::string& path) {
  if (path.empty()) return "";
  std::error_code error;
  const std::filesystem::path file(path);
  if (std::filesystem::is_directory(file, error))
    return absl::StrCat(flag, " ", path, ": is a folder");
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : ".";
  if (!std::filesystem::is_directory(folder, error)) {
    return absl::StrCat(flag, " ", path, ": no folder ", folder.string());
  }
  if (access(folder.c_str(), W_OK) != 0) {
    return absl::StrCat(flag, " ", path, ": cannot write in ", folder.string());
  }
  return "";
}

// Writes `text` (made for `flag`) to `path`: 0, or the exit code after a one-line message.
int WriteOutput(const std::string& flag, const std::string& path,
                const absl::StatusOr<std::string>& text) {
  if (!text.ok()) return Fail(2, absl::StrCat(flag, " ", path, ": ", text.status().message()));
  std::ofstream file(path);
  file << *text;
  return file ? 0 : Fail(2, absl::StrCat(flag, " ", path, ": cannot write the file"));
}

// Writes the --svg and --html drawings asked for, from one build of the job's cell in this
// process: 0, or the exit code after a one-line message.
int WriteDrawings(const SolveArgs& args, const v1::SolveJob& job,
                  const std::filesystem::path& job_dir, const v1::SolveResult& result) {
  if (args.svg.empty() && args.html.empty()) return 0;
  const absl::StatusOr<server::LoadedJob> loaded = server::LoadJob(job, job_dir);
  if (!loaded.ok()) {
    const auto& [flag, path] =
        args.svg.empty() ? std::pair{"--html", args.html} : std::pair{"--svg", args.svg};
    return Fail(2, absl::StrCat(flag, " ", path, ": ", loaded.status().message()));
  }
  if (!args.svg.empty()) {
    if (const int code = WriteOutput("--svg", args.svg, PlotSvg(*loaded, result))) return code;
  }
  if (!args.html.empty()) {
    if (const int code = WriteOutput("--html", args.html, TourHtml(*loaded, result))) return code;
  }
  return 0;
}

int RunSolve(const SolveArgs& args) {
  for (const auto& [flag, path] : {std::pair{"--out", &args.out}, std::pair{"--svg", &args.svg},
                                   std::pair{"--html", &args.html}}) {
    if (const std::string why = WhyNotWritable(flag, *path); !why.empty()) return Fail(2, why);
  }
  auto proto = api::ReadJobFile(args.job);
  if (!proto.ok()) return Fail(2, std::string(proto.status().message()));
  if (args.method == "robotsp") proto->mutable_options()->set_method(v1::METHOD_ROBOTSP);
  if (args.method == "taskseq") proto->mutable_options()->set_method(v1::METHOD_TASKSEQ);
  if (args.seed != 0) proto->mutable_options()->set_seed(args.seed);
  const std::filesystem::path job_dir = std::filesystem::path(args.job).parent_path();
  v1::SolveJob job = *proto;
  // The job's files are read here, so any server (in-process or remote) gets them inline.
  if (auto read = api::InlineJobFiles(job, job_dir); !read.ok()) {
    return Fail(ExitCodeOf(read), absl::StrCat(args.job, ": ", read.message()));
  }
  auto service = Connect(args.connection);
  if (!service.ok()) return Fail(2, std::string(service.status().message()));

  ProgressBar bar(isatty(STDERR_FILENO) != 0);
  const auto on_event = [&](const v1::SolveEvent& event) {
    if (event.has_accepted() && event.accepted().queue_position() > 0) {
      std::fprintf(stderr, "taskseq: %s queued, place %d\n", event.accepted().job_id().c_str(),
                   event.accepted().queue_position());
    } else if (event.has_started()) {
      for (const std::string& note : event.started().notes()) {
        bar.Finish();
        std::fprintf(stderr, "taskseq: %s\n", note.c_str());
      }
    } else if (event.has_progress()) {
      const v1::Progress& p = event.progress();
      // The bar fills over the whole solve; the stage names where it is.
      bar.Update({p.stage(), p.overall(), 1.0,
                  p.has_best_cost() ? p.best_cost() : std::numeric_limits<double>::infinity(),
                  p.message()});
    }
  };
  auto result = service->client->Solve(job, on_event, args.timeout_s);
  bar.Finish();
  if (!result.ok()) {
    // The job file's robot.urdf went as robot.upload: name the fields as the file does.
    const absl::Status status =
        proto->robot().has_urdf() ? api::AsUrdfRobotError(result.status()) : result.status();
    return Fail(ExitCodeOf(status), absl::StrCat(args.job, ": ", status.message()));
  }

  if (!args.out.empty()) {
    if (const int code = WriteOutput("--out", args.out, ResultJson(*result) + "\n")) return code;
  }
  if (const int code = WriteDrawings(args, *proto, job_dir, *result)) return code;
  const bool home = job.home_size() > 0;
  const int reached = result->stops_size() - (home ? 1 : 0);
  std::printf("%s (%s): %d of %d tasks reached, %d unreachable; cost %.4f rad over %d legs\n",
              result->name().c_str(),
              result->method() == v1::METHOD_ROBOTSP ? "robotsp" : "taskseq", reached,
              job.tasks_size(), result->unreachable_size(), result->cost(), result->legs_size());
  for (const auto& u : result->unreachable()) {
    std::printf("  unreachable %s: %s\n", u.task_id().c_str(), u.reason().c_str());
  }
  double total = 0.0;
  std::string stages;
  for (const auto& t : result->timings()) {
    total += t.seconds();
    stages += absl::StrFormat(" %s %.3f", t.stage(), t.seconds());
  }
  std::printf("time %.3f s:%s%s\n", total, stages.c_str(),
              result->stats().roadmap_cached() ? " (cached roadmap)" : "");
  return 0;
}

}  // namespace

void AddSolveCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* cmd = app.add_subcommand("solve", "Solve a sequencing job (JSON)");
  cmd->add_option("job", args->job, "Job file: a taskseq.v1.SolveJob in JSON")->required();
  cmd->add_option("--out", args->out, "Write the result as JSON");
  cmd->add_option("--svg", args->svg,
                  "Write a plot as SVG (planar: task and joint space; robots: tool path, top and "
                  "side)");
  cmd->add_option("--html", args->html,
                  "Write the tour as a self-contained web page: the cell in 3-D, the arm animated");
  cmd->add_option("--method", args->method, "taskseq or robotsp (default: the job's)")
      ->check(CLI::IsMember({"taskseq", "robotsp"}));
  cmd->add_option("--seed", args->seed, "Random seed (default: the job's)");
  cmd->add_option("--timeout", args->timeout_s, "Deadline of the solve [s] (0: none)")
      ->check(CLI::NonNegativeNumber);
  AddConnectionFlags(*cmd, args->connection);
  cmd->callback([args, &exit_code] { exit_code = RunSolve(*args); });
}

}  // namespace taskseq::client
