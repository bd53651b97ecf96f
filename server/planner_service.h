#pragma once

/// @file
/// The Planner gRPC service: a thin transport over the core. Jobs are translated by job.h,
/// models and roadmaps live in the ModelCache, solves are admitted by Admission and run by
/// SolveSession; errors become statuses in status_mapping only.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>
#include "absl/status/statusor.h"

#include "core/sequencing/problem.h"
#include "server/admission.h"
#include "server/model_cache.h"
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

/// A solve's job, resolved: its workspace, options and what was loaded.
struct PreparedJob {
  std::shared_ptr<Workspace> workspace;
  v1::SolveJob job;  ///< Files read in; robot and obstacles now live in the workspace.
  sequencing::SequencingOptions options;
  std::vector<std::string> notes;
};

/// The service. Solve uses gRPC's callback API (its stream stays readable while the solve
/// runs, for updates and cancellation); the other methods are synchronous.
class PlannerService final : public v1::Planner::WithCallbackMethod_Solve<v1::Planner::Service> {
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

  /// InvalidArgument naming `field` when the service has no model root to read files in.
  absl::Status CheckModelRoot(const std::string& field) const;

  /// Unauthenticated unless the token is set and the call carries it.
  absl::Status Authorize(const grpc::ServerContextBase& context) const;

  /// Resolves a job's robot, obstacles and workspace (reading files only inside the model
  /// root) and checks its tasks and options.
  absl::StatusOr<PreparedJob> PrepareJob(v1::SolveJob job);

  /// ResourceExhausted naming --max-job-memory-mb when a job of `bytes` (as sent) would
  /// not fit its memory: the service holds a few copies of it before the core sees it.
  absl::Status CheckRequestSize(size_t bytes) const;

  /// ResourceExhausted naming --max-message-mb when a result of `bytes` is larger than the
  /// server may send (gRPC would drop it, and the client would see only a transport error).
  absl::Status CheckResultSize(size_t bytes) const;

  /// A fresh id for a request's log line and a solve's job id: this service's random
  /// instance id and a counter ("3f9a0c1e-000042"), so ids do not repeat across restarts.
  std::string NextRequestId();

  /// Cancels every running and queued solve (shutdown).
  void CancelAll();

  /// Waits until every session has ended (its worker too), or `deadline`; false on timeout.
  bool WaitForSessions(std::chrono::steady_clock::time_point deadline);

  /// Solves told to stop (their call ended, or their deadline, limit or cancel tripped) more
  /// than `seconds` ago whose worker still runs: work that does not stop when told to. A
  /// server with any is not healthy. Call it periodically: it notes when stops trip.
  int StuckSolves(double seconds);

  /// Writes what the caches learned since (roadmap edge verdicts) to the cache directory.
  void Persist() { cache_.Persist(); }

  /// The caches and the admission gate solve sessions use.
  ModelCache& cache() { return cache_; }
  Admission& admission() { return admission_; }
  /// Called by a session as it runs a solve (`stop`: its job's, time limit included) and
  /// between solves (its call's): the stop StuckSolves watches.
  void WatchStop(const void* session, const common::Termination& stop);
  /// Called by a session when its call ends (gRPC is done with it); its worker may run on.
  void CallEnded(const void* session);
  /// Called by a session when it ends: its call and its worker are done.
  void SolveEnded(const void* session);
  /// Called by a session just before it ends with OK.
  void CountCompleted() { ++solves_completed_; }
  /// Called by a session when it starts, with its call's stop and gRPC's peer string. It is
  /// registered in any case; ResourceExhausted when it is one stream too many, for the
  /// server or for its client's address.
  absl::Status SolveStarted(const void* session, const common::Termination& stop,
                            const std::string& peer);
  /// How long a Solve stream may be idle [s].
  double idle_stream_seconds() const { return options_.idle_stream_seconds; }

  /// `stop`, plus the per-job time limit from now on (if any).
  common::Termination WithJobTimeLimit(const common::Termination& stop) const;

  /// `status`, its message extended by which server limit it hit when it is a
  /// DeadlineExceeded that `client_stop` (the client's deadline) did not cause.
  absl::Status ExplainLimit(const absl::Status& status,
                            const common::Termination& client_stop) const;

 private:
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
};

}  // namespace taskseq::server
