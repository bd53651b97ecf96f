// The service on loopback: latency of cold and warm solves of the planar job beside the
// core solving it directly (no service), throughput and p50/p99 latency for 1, 4 and 16
// concurrent clients, and how fast a cancelled solve stops.
//   build/bench/service_bench [--reps 5] [--solves 32]

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "api/job_files.h"
#include "client/loopback_server.h"
#include "server/job.h"

namespace {

using namespace taskseq;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return 0.0;
  const double at = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(at);
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double Median(const std::vector<double>& v) { return Quantile(v, 0.5); }

v1::SolveJob PlanarJob() {
  auto job = api::ReadJobFile(std::string(TASKSEQ_SOURCE_DIR) + "/examples/planar_rr.json");
  if (!job.ok()) {
    std::fprintf(stderr, "%s\n", std::string(job.status().message()).c_str());
    std::exit(1);
  }
  return *job;
}

double SolveOrDie(client::PlannerClient& c, const v1::SolveJob& job) {
  const auto start = Clock::now();
  auto result = c.Solve(job, {});
  if (!result.ok()) {
    std::fprintf(stderr, "solve: %s\n", std::string(result.status().message()).c_str());
    std::exit(1);
  }
  return Seconds(start);
}

void ColdAndWarm(int reps) {
  const v1::SolveJob job = PlanarJob();
  std::vector<double> direct;
  std::vector<double> cold;
  std::vector<double> warm;
  for (int r = 0; r < reps; ++r) {
    {
      const auto start = Clock::now();
      auto loaded = server::LoadJob(job);
      auto result = sequencing::Solve(loaded->problem, loaded->options);
      if (!result.ok()) std::exit(1);
      direct.push_back(Seconds(start));
    }
    client::LoopbackServer server({});  // A fresh server: nothing cached.
    auto c = server.Client();
    cold.push_back(SolveOrDie(*c, job));
    warm.push_back(SolveOrDie(*c, job));
  }
  const double base = Median(direct);
  std::printf("\nplanar job (30 tasks), %d reps, medians\n", reps);
  std::printf("%-44s %10s %12s\n", "", "latency s", "vs direct");
  std::printf("%-44s %10.3f %12.2f\n", "core Solve, no service (baseline)", base, 1.0);
  std::printf("%-44s %10.3f %12.2f\n", "service cold (new server, nothing cached)", Median(cold),
              Median(cold) / base);
  std::printf("%-44s %10.3f %12.2f\n", "service warm (cached roadmap and legs)", Median(warm),
              Median(warm) / base);
  std::printf("cold / warm = %.1fx\n", Median(cold) / Median(warm));
}

void Throughput(int solves) {
  const v1::SolveJob job = PlanarJob();
  server::ServiceOptions options;
  options.max_concurrent = 2;
  options.max_queue = 64;
  client::LoopbackServer server(options);
  SolveOrDie(*server.Client(), job);  // Warm the workspace.
  std::printf("\nthroughput, warm planar job, %d solves per row, server: 2 running, queue 64\n",
              solves);
  std::printf("%-8s %12s %12s %10s %10s %8s %12s\n", "clients", "solves/s", "vs 1 client", "p50 s",
              "p99 s", "errors", "peak queued");
  double single = 0.0;
  for (const int clients : {1, 4, 16}) {
    std::vector<std::vector<double>> latencies(clients);
    std::atomic<int> errors{0};
    std::atomic<int> next{0};
    std::atomic<bool> done{false};
    int peak = 0;
    std::thread watcher([&] {
      auto c = server.Client();
      while (!done.load()) {
        auto info = c->GetServerInfo();
        if (info.ok()) peak = std::max(peak, info->queued_solves());
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    });
    const auto start = Clock::now();
    std::vector<std::thread> threads;
    for (int i = 0; i < clients; ++i) {
      threads.emplace_back([&, i] {
        auto c = server.Client();
        while (next.fetch_add(1) < solves) {
          const auto t0 = Clock::now();
          auto result = c->Solve(job, {});
          if (!result.ok()) ++errors;
          latencies[i].push_back(Seconds(t0));
        }
      });
    }
    for (auto& t : threads) t.join();
    const double wall = Seconds(start);
    done = true;
    watcher.join();
    std::vector<double> all;
    for (const auto& l : latencies) all.insert(all.end(), l.begin(), l.end());
    const double rate = static_cast<double>(solves) / wall;
    if (clients == 1) single = rate;
    std::printf("%-8d %12.2f %12.2f %10.3f %10.3f %8d %12d\n", clients, rate, rate / single,
                Quantile(all, 0.5), Quantile(all, 0.99), errors.load(), peak);
  }
}

// Cancels cold solves of the planar job at delays spread over its run, so every stage is
// hit, and times until the solve's work stopped (no solve running on the server).
void Cancellation(int reps) {
  const v1::SolveJob job = PlanarJob();
  std::vector<double> by_call;
  std::vector<double> by_message;
  std::map<std::string, std::vector<double>> by_stage;
  const int runs = 4 * reps;
  for (int r = 0; r < runs; ++r) {
    const bool message = r % 2 == 1;
    client::LoopbackServer server({});
    auto info = server.Client();  // Connected before the clock starts.
    if (!info->GetServerInfo().ok()) std::exit(1);
    auto c = server.Client();
    auto context = c->NewContext(120);
    auto stream = c->stub().Solve(context.get());
    v1::SolveRequest request;
    *request.mutable_job() = job;
    stream->Write(request);
    request.Clear();
    request.mutable_start();
    stream->Write(request);
    std::mutex mutex;
    std::string stage = "queued";
    std::thread reader([&] {
      v1::SolveEvent event;
      while (stream->Read(&event)) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (event.has_progress()) stage = event.progress().stage();
        if (event.has_result()) stage = "done";
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(20 + 900 * r / runs));
    std::string at;
    {
      const std::lock_guard<std::mutex> lock(mutex);
      at = stage;
    }
    const auto start = Clock::now();
    if (message) {
      request.Clear();
      request.mutable_cancel();
      stream->Write(request);
    } else {
      context->TryCancel();
    }
    while (info->GetServerInfo()->running_solves() != 0) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    const double ms = Seconds(start) * 1000.0;
    reader.join();
    stream->Finish();
    if (at == "done") continue;  // Finished before the cancel: nothing to time.
    (message ? by_message : by_call).push_back(ms);
    by_stage[at].push_back(ms);
  }
  std::printf(
      "\ncancellation of cold planar solves, %d cancels spread over the solve, until its\n"
      "work stopped (no solve running on the server)\n",
      runs);
  std::printf("%-28s %6s %10s %10s %10s\n", "", "n", "median ms", "max ms", "target ms");
  const auto row = [](const std::string& label, const std::vector<double>& v) {
    if (v.empty()) return;
    std::printf("%-28s %6zu %10.1f %10.1f %10d\n", label.c_str(), v.size(), Median(v),
                *std::max_element(v.begin(), v.end()), 100);
  };
  row("call cancelled", by_call);
  row("cancel message", by_message);
  for (const auto& [stage, v] : by_stage) row("  during " + stage, v);
}

}  // namespace

int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape): a benchmark may abort
  int reps = 5;
  int solves = 32;
  CLI::App app{"service_bench: cold and warm solves, throughput and cancellation on loopback"};
  app.add_option("--reps", reps, "Runs a figure")->check(CLI::Range(1, 1000));
  app.add_option("--solves", solves, "Solves per client count")->check(CLI::Range(1, 100000));
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);  // No per-request log lines in the tables.
  ColdAndWarm(reps);
  Throughput(solves);
  Cancellation(reps);
  return 0;
}
