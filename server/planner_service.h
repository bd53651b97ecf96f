#pragma once

/// @file
/// The Planner gRPC service: a thin transport over the core. Jobs are translated by job.h,
/// models and roadmaps live in the ModelCache, solves are admitted by Admission and run by
/// SolveSession (which sees the service as a SolveHost); errors become statuses in
/// status_mapping only.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include <grpcpp/grpcpp.h>
#include "absl/status/statusor.h"

#include "server/admission.h"
#include "server/model_cache.h"
#include "server/solve_host.h"
#include "taskseq/v1/planner_service.grpc.pb.h"

namespace taskseq::server {

/// How the service runs.
struct ServiceOptions {
  /// URDF, SRDF and scene paths in requests resolve only inside this folder; empty: the
  /// service reads no files (robots must be uploaded or sent inline).
  std::filesystem::path model_root;
  ModelCache::Options cache;
  int max_concurrent = 2;  ///< Solves running at once.
  int max_queue = 64;      ///< Solves waiting; more are refused (RESOURCE_EXHAUSTED).
  /// Solve streams open at once (running, queued, or idle between updates), and from one
  /// client address; more are refused (RESOURCE_EXHAUSTED).
  int max_streams = 128;
  int max_streams_per_client = 32;
  /// A Solve stream that neither sends a message nor has a solve running for this long
  /// [s] is ended (DEADLINE_EXCEEDED naming --idle-stream-s).
  double idle_stream_seconds = 300.0;
  /// Most seconds one job may run once admitted (workspace build included), and one
  /// CreateWorkspace; past it DEADLINE_EXCEEDED. 0: no limit (the client's deadline holds).
  double max_job_seconds = 0.0;
  /// Most estimated memory [bytes] one job may use (its roadmap build, configurations,
  /// pairs, GTSP matrices); past it RESOURCE_EXHAUSTED before it is allocated. 0: no limit.
  double max_job_memory_bytes = 4.0 * (1 << 30);
  std::string auth_token;  ///< Non-empty: "authorization: Bearer <token>" is required.
  /// Largest message the server sends [bytes] (gRPC's limit, --max-message-mb); 0: none.
  size_t max_message_bytes = 0;
  std::string version;
};

/// The service. Solve uses gRPC's callback API (its stream stays readable while the solve
/// runs, for updates and cancellation); the other methods are synchronous.
class PlannerService final : public v1::Planner::WithCallbackMethod_Solve<v1::Planner::Service>,
                             public SolveHost {
 public:
  /// A service; it opens its cache directory, if any, lazily.
  explicit PlannerService(ServiceOptions options);
  ~PlannerService() override;

  grpc::Status UploadRobot(grpc::ServerContext* context, const v1::RobotUpload* request,
                           v1::UploadRobotResponse* response) override;
  grpc::Status CreateWorkspace(grpc::ServerContext* context,
                               const v1::CreateWorkspaceRequest* request,
                               grpc::ServerWriter<v1::WorkspaceEvent>* writer) override;
  grpc::Status GetWorkspace(grpc::ServerContext* context, const v1::GetWorkspaceRequest* request,
                            v1::Workspace* response) override;
  grpc::Status ListWorkspaces(grpc::ServerContext* context,
                              const v1::ListWorkspacesRequest* request,
                              v1::ListWorkspacesResponse* response) override;
  grpc::Status DeleteWorkspace(grpc::ServerContext* context,
                               const v1::DeleteWorkspaceRequest* request,
                               v1::DeleteWorkspaceResponse* response) override;
  grpc::Status GetServerInfo(grpc::ServerContext* context, const v1::GetServerInfoRequest* request,
                             v1::ServerInfo* response) override;
  grpc::ServerBidiReactor<v1::SolveRequest, v1::SolveEvent>* Solve(
      grpc::CallbackServerContext* context) override;

  /// A fresh id for a request's log line and a solve's job id: this service's random
  /// instance id and a counter ("3f9a0c1e-000042"), so ids do not repeat across restarts.
  std::string NextRequestId() override;

  /// Cancels every running and queued solve (shutdown).
  void CancelAll();

  /// Waits until every session has ended and its worker's thread has exited, or `deadline`;
  /// false on timeout.
  bool WaitForSessions(std::chrono::steady_clock::time_point deadline);

  /// Solves told to stop (their call ended, or their deadline, limit or cancel tripped) more
  /// than `seconds` ago whose worker still runs: work that does not stop when told to. A
  /// server with any is not healthy. Call it periodically: it notes when stops trip.
  int StuckSolves(double seconds);

  /// Writes what the caches learned since (roadmap edge verdicts) to the cache directory.
  void Persist() { cache_.Persist(); }

  /// The admission gate (shutdown closes it).
  Admission& admission() override { return admission_; }

 private:
  // SolveHost, for the sessions (their docs there).
  absl::Status Authorize(const grpc::ServerContextBase& context) const override;
  absl::StatusOr<PreparedJob> PrepareJob(v1::SolveJob job) override;
  absl::Status CheckRequestSize(size_t bytes) const override;
  absl::Status CheckResultSize(size_t bytes) const override;
  ModelCache& cache() override { return cache_; }
  absl::Status SolveStarted(const void* session, const common::Termination& stop,
                            const std::string& peer) override;
  void WatchStop(const void* session, const common::Termination& stop) override;
  absl::Status StartWorker(const void* session, std::function<void()> work) override;
  void CallEnded(const void* session) override;
  void SolveEnded(const void* session) override;
  void CountCompleted() override { ++solves_completed_; }
  double idle_stream_seconds() const override { return options_.idle_stream_seconds; }
  common::Termination WithJobTimeLimit(const common::Termination& stop) const override;
  absl::Status ExplainLimit(const absl::Status& status,
                            const common::Termination& client_stop) const override;

  /// InvalidArgument naming `field` when the service has no model root to read files in.
  absl::Status CheckModelRoot(const std::string& field) const;

  /// Joins the threads of ended sessions' workers (not under sessions_mutex_).
  void JoinEndedWorkers();

  const ServiceOptions options_;
  const std::string instance_id_;
  ModelCache cache_;
  Admission admission_;
  std::atomic<long> next_id_{1};
  std::atomic<long> solves_completed_{0};
  // A session's stop, and since when it has been told to stop (its call ended or its stop
  // tripped, as StuckSolves or CallEnded saw); unset while it may run.
  struct SessionEntry {
    const void* session;
    common::Termination stop;
    std::optional<std::chrono::steady_clock::time_point> stopping_since;
    std::string client;     // the peer's address without its port
    bool call_open = true;  // until CallEnded: an open stream, counted against the bounds
  };
  std::mutex sessions_mutex_;
  std::condition_variable sessions_changed_;
  std::vector<SessionEntry> sessions_;
  // The workers' threads: of sessions still registered, then of ended ones, which are joined
  // (each has at most its session's deletion left to run) by the next StartWorker, by
  // WaitForSessions and by the destructor.
  std::unordered_map<const void*, std::thread> workers_;
  std::vector<std::thread> ended_workers_;
};

}  // namespace taskseq::server
