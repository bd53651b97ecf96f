// taskseq-server: the Planner service over gRPC, with health checking and reflection.

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "absl/strings/ascii.h"
#include "core/taskseq_core.h"
#include "server/planner_service.h"
#include "server/reflection_guard.h"

namespace {

struct Flags {
  std::string listen = "127.0.0.1:50051";
  std::string cache_dir;
  std::string model_root;
  int max_concurrent = 2;
  int max_queue = 64;
  int max_streams = 128;
  int max_streams_per_client = 32;
  double idle_stream_s = 300;
  int threads = 0;
  double memory_budget_mb = 4096;
  double max_job_memory_mb = 4096;
  double max_job_s = 0;
  std::string token_file;
  bool read_collada = false;
  std::string tls_cert;
  std::string tls_key;
  int max_message_mb = 64;
  double grace_s = 10;
  double stuck_s = 5;
  std::string log_level = "info";
};

bool ReadFile(const std::string& path, std::string& out) {
  std::ifstream in(path);
  if (!in) return false;
  std::stringstream text;
  text << in.rdbuf();
  out = text.str();
  return true;
}

// How long shutdown waits for cancelled solves' workers once every call has ended.
constexpr auto kWorkerStopWait = std::chrono::seconds(2);
// After the grace, how long gRPC may still take to send what is written.
constexpr auto kResultMargin = std::chrono::milliseconds(300);

// Waits for SIGTERM or SIGINT and returns it; meanwhile, once a second, health says
// NOT_SERVING while some solve has not stopped `stuck_s` seconds after it was told to, so
// that a liveness probe restarts the server.
int WatchUntilSignal(const sigset_t& signals, taskseq::server::PlannerService& service,
                     grpc::HealthCheckServiceInterface& health, double stuck_s) {
  const timespec period{1, 0};
  bool serving = true;
  while (true) {
    const int signal = sigtimedwait(&signals, nullptr, &period);
    if (signal > 0) return signal;
    const int stuck = service.StuckSolves(stuck_s);
    if ((stuck == 0) != serving) {
      serving = stuck == 0;
      if (serving) {
        spdlog::info("health: SERVING again (no stuck solve)");
      } else {
        spdlog::error("health: NOT_SERVING: {} solves still run {} s after they were told to stop",
                      stuck, stuck_s);
      }
      health.SetServingStatus(serving);
    }
  }
}

int Serve(const Flags& flags) {
  // Logs go to stderr; stdout carries only the address line, for scripts.
  spdlog::set_default_logger(spdlog::stderr_color_mt("taskseq-server"));
  spdlog::set_level(spdlog::level::from_str(flags.log_level));
  taskseq::server::ServiceOptions options;
  options.model_root = flags.model_root;
  // "none" means memory only, as it does for the CLI (whose default is a folder).
  const std::string cache_dir = flags.cache_dir == "none" ? "" : flags.cache_dir;
  options.cache.dir = cache_dir;
  options.cache.memory_budget_bytes = static_cast<size_t>(flags.memory_budget_mb * 1048576.0);
  options.cache.read_collada = flags.read_collada;
  options.max_concurrent = flags.max_concurrent;
  options.max_queue = flags.max_queue;
  options.max_streams = flags.max_streams;
  options.max_streams_per_client = flags.max_streams_per_client;
  options.idle_stream_seconds = flags.idle_stream_s;
  options.max_job_memory_bytes = flags.max_job_memory_mb * 1048576.0;
  options.max_job_seconds = flags.max_job_s;
  options.version = std::string(taskseq::Version());
  options.max_message_bytes = static_cast<size_t>(flags.max_message_mb) << 20;
  if (!flags.token_file.empty()) {
    if (!ReadFile(flags.token_file, options.auth_token)) {
      std::fprintf(stderr, "taskseq-server: --token-file %s: cannot read it\n",
                   flags.token_file.c_str());
      return 2;
    }
    options.auth_token = std::string(absl::StripAsciiWhitespace(options.auth_token));
    // A blank token would turn authentication off without a word.
    if (options.auth_token.empty()) {
      std::fprintf(stderr, "taskseq-server: --token-file %s: the token is empty\n",
                   flags.token_file.c_str());
      return 2;
    }
  } else if (const char* token = std::getenv("TASKSEQ_TOKEN"); token != nullptr) {
    options.auth_token = std::string(absl::StripAsciiWhitespace(token));
    if (options.auth_token.empty()) {
      std::fprintf(stderr,
                   "taskseq-server: TASKSEQ_TOKEN is set but empty; unset it to run without a "
                   "token\n");
      return 2;
    }
  }
  std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials();
  if (!flags.tls_cert.empty() || !flags.tls_key.empty()) {
    grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
    if (!ReadFile(flags.tls_cert, pair.cert_chain) || !ReadFile(flags.tls_key, pair.private_key)) {
      std::fprintf(stderr, "taskseq-server: --tls-cert and --tls-key: cannot read both files\n");
      return 2;
    }
    grpc::SslServerCredentialsOptions ssl;
    ssl.pem_key_cert_pairs.push_back(pair);
    credentials = grpc::SslServerCredentials(ssl);
  }

  // SIGTERM and SIGINT are taken by sigwait below, not by a handler.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  taskseq::server::PlannerService service(options);
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(flags.listen, credentials, &port);
  builder.RegisterService(&service);
  if (!options.auth_token.empty()) {
    std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> guards;
    guards.push_back(std::make_unique<taskseq::server::ReflectionGuardFactory>(options.auth_token));
    builder.experimental().SetInterceptorCreators(std::move(guards));
  }
  builder.SetMaxReceiveMessageSize(flags.max_message_mb << 20);
  builder.SetMaxSendMessageSize(flags.max_message_mb << 20);
  if (flags.threads > 0) {
    grpc::ResourceQuota quota("taskseq");
    quota.SetMaxThreads(flags.threads);
    builder.SetResourceQuota(quota);
  }
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) {
    std::fprintf(stderr, "taskseq-server: --listen %s: cannot listen there\n",
                 flags.listen.c_str());
    return 2;
  }
  const std::string host = flags.listen.substr(0, flags.listen.rfind(':'));
  spdlog::info("taskseq-server {} listening on {}:{} (cache {}, model root {}, {} concurrent)",
               options.version, host, port, cache_dir.empty() ? "memory" : cache_dir,
               flags.model_root.empty() ? "none" : flags.model_root, flags.max_concurrent);
  std::fprintf(stdout, "listening on %s:%d\n", host.c_str(), port);
  std::fflush(stdout);

  grpc::HealthCheckServiceInterface* health = server->GetHealthCheckService();
  health->SetServingStatus(taskseq::v1::Planner::service_full_name(), true);
  const int signal = WatchUntilSignal(signals, service, *health, flags.stuck_s);
  spdlog::info("signal {}: shutting down, {} s grace for solves in flight", signal, flags.grace_s);
  health->Shutdown();
  // Solves and workspace builds in flight may finish within the grace period; new ones are
  // refused. The grace is given here, not as gRPC's Shutdown deadline: that one also waits
  // on idle client connections (an idle Python channel held an idle server 5 s). Then gRPC
  // cancels what is left (streams open for updates), which stops their solves; the margin
  // lets a result just made reach its client.
  service.admission().Close();
  if (!service.admission().WaitUntilIdle(
          std::chrono::steady_clock::now() +
          std::chrono::milliseconds(static_cast<long>(flags.grace_s * 1000.0)))) {
    spdlog::warn("the {} s grace ran out: cancelling the solves still running ({}) and queued ({})",
                 flags.grace_s, service.admission().running(), service.admission().queued());
  }
  server->Shutdown(std::chrono::system_clock::now() + kResultMargin);
  service.CancelAll();
  server->Wait();
  // Every call has ended; their workers were cancelled and stop within milliseconds, unless
  // one is stuck. A stuck worker still uses the service: exit without tearing it down.
  if (!service.WaitForSessions(std::chrono::steady_clock::now() + kWorkerStopWait)) {
    spdlog::error("{} solves did not stop when cancelled; exiting without writing the cache",
                  service.StuckSolves(0));
    std::_Exit(1);
  }
  service.Persist();
  spdlog::info("stopped");
  return 0;
}

int Run(int argc, char** argv) {
  Flags flags;
  CLI::App app{"taskseq-server: the taskseq planning service (gRPC)"};
  app.add_option("--listen", flags.listen, "HOST:PORT to listen on (port 0: any free port)");
  app.add_option("--cache-dir", flags.cache_dir,
                 "Keep robots and roadmaps here across restarts (default or none: memory only)");
  app.add_option("--model-root", flags.model_root,
                 "Requests may name URDF, SRDF and scene files inside this folder only");
  app.add_option("--max-concurrent", flags.max_concurrent, "Solves running at once")
      ->check(CLI::Range(1, 1024));
  app.add_option("--max-queue", flags.max_queue, "Solves waiting; more get RESOURCE_EXHAUSTED")
      ->check(CLI::Range(0, 100000));
  app.add_option("--max-streams", flags.max_streams,
                 "Solve streams open at once (running, queued or idle between updates); more get "
                 "RESOURCE_EXHAUSTED")
      ->check(CLI::Range(1, 100000));
  app.add_option("--max-streams-per-client", flags.max_streams_per_client,
                 "Solve streams open at once from one client address")
      ->check(CLI::Range(1, 100000));
  app.add_option("--idle-stream-s", flags.idle_stream_s,
                 "End a Solve stream with no message and no solve running for this long")
      ->check(CLI::Range(0.1, 86400.0));
  app.add_option("--threads", flags.threads, "Most gRPC threads (0: gRPC's default)")
      ->check(CLI::Range(0, 4096));
  app.add_option("--memory-budget-mb", flags.memory_budget_mb, "Cache memory before LRU eviction")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-job-memory-mb", flags.max_job_memory_mb,
                 "Estimated memory one job may use; more: RESOURCE_EXHAUSTED (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--max-job-s", flags.max_job_s,
                 "Seconds one job may run once admitted; more: DEADLINE_EXCEEDED (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--token-file", flags.token_file,
                 "Require 'authorization: Bearer <token>' (default: $TASKSEQ_TOKEN if set)");
  app.add_option("--tls-cert", flags.tls_cert, "TLS certificate chain (PEM)");
  app.add_option("--tls-key", flags.tls_key, "TLS private key (PEM)");
  app.add_option("--max-message-mb", flags.max_message_mb, "Largest message in or out")
      ->check(CLI::Range(1, 2047));
  app.add_option("--grace-s", flags.grace_s, "On SIGTERM, seconds for solves in flight")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--stuck-s", flags.stuck_s,
                 "Health is NOT_SERVING while a solve runs this long after it was told to stop")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_flag("--read-collada", flags.read_collada,
               "Read COLLADA (.dae) collision meshes: for trusted uploads only, as assimp's "
               "importer is not safe on hostile files");
  app.add_option("--log-level", flags.log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return Serve(flags);
}

}  // namespace

int main(int argc, char** argv) {
  // A last resort: the service returns errors as values; nothing may escape as a crash.
  try {
    return Run(argc, argv);
  } catch (...) {
    std::fprintf(stderr, "taskseq-server: internal error\n");
    return 3;
  }
}
