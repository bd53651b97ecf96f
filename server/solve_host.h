#pragma once

/// @file
/// What a Solve session needs from the service that runs it: the caches, the admission gate,
/// the checks and limits a job meets, and the register of open sessions. PlannerService is
/// one; SolveSession sees only this.

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>
#include "absl/status/statusor.h"

#include "core/common/termination.h"
#include "core/sequencing/problem.h"
#include "server/admission.h"
#include "server/model_cache.h"
#include "taskseq/v1/planner_service.pb.h"

namespace taskseq::server {

/// A solve's job, resolved and converted once: its workspace (robot, obstacles, roadmap),
/// its problem in the workspace's cell, its options and what was loaded.
struct PreparedJob {
  std::shared_ptr<Workspace> workspace;
  std::string name;             ///< The job's name, "job" when it has none.
  sequencing::Problem problem;  ///< Tasks and home, checked; its cell is the workspace's.
  sequencing::SequencingOptions options;
  std::vector<std::string> notes;
};

/// The service as its Solve sessions use it. Thread-safe.
class SolveHost {
 public:
  virtual ~SolveHost() = default;

  /// Unauthenticated unless the token is set and the call carries it.
  virtual absl::Status Authorize(const grpc::ServerContextBase& context) const = 0;

  /// Resolves a job's robot, obstacles and workspace (reading files only inside the model
  /// root) and converts its tasks, home and options: the one conversion a job goes through.
  virtual absl::StatusOr<PreparedJob> PrepareJob(v1::SolveJob job) = 0;

  /// ResourceExhausted naming --max-job-memory-mb when a job of `bytes` (as sent) would
  /// not fit its memory: reading and converting a job takes many times its size.
  virtual absl::Status CheckRequestSize(size_t bytes) const = 0;

  /// ResourceExhausted naming --max-message-mb when a result of `bytes` is larger than the
  /// server may send (gRPC would drop it, and the client would see only a transport error).
  virtual absl::Status CheckResultSize(size_t bytes) const = 0;

  /// A fresh id for a request's log line and a solve's job id, unique across restarts.
  virtual std::string NextRequestId() = 0;

  /// The caches and the admission gate solves share.
  virtual ModelCache& cache() = 0;
  virtual Admission& admission() = 0;

  /// Called by a session when it starts, with its call's stop and gRPC's peer string. It is
  /// registered in any case; ResourceExhausted when it is one stream too many, for the
  /// server or for its client's address.
  virtual absl::Status SolveStarted(const void* session, const common::Termination& stop,
                                    const std::string& peer) = 0;
  /// Called by a session as it runs a solve (`stop`: its job's, time limit included) and
  /// between solves (its call's): the stop the service watches for work that does not stop.
  virtual void WatchStop(const void* session, const common::Termination& stop) = 0;
  /// Runs a registered session's worker on a thread the service owns. The service joins it
  /// once the session has ended (SolveEnded), so no worker outlives the service: at shutdown,
  /// nothing of a solve still runs while the process tears down. ResourceExhausted when the
  /// system has no thread to give (its process or container limit): then `work` never runs.
  virtual absl::Status StartWorker(const void* session, std::function<void()> work) = 0;
  /// Called by a session when its call ends (gRPC is done with it); its worker may run on.
  virtual void CallEnded(const void* session) = 0;
  /// Called by a session when it ends: its call and its worker are done.
  virtual void SolveEnded(const void* session) = 0;
  /// Called by a session just before it ends with OK.
  virtual void CountCompleted() = 0;

  /// How long a Solve stream may be idle [s].
  virtual double idle_stream_seconds() const = 0;
  /// `stop`, plus the per-job time limit from now on (if any).
  virtual common::Termination WithJobTimeLimit(const common::Termination& stop) const = 0;
  /// `status`, its message extended by which server limit it hit when it is a
  /// DeadlineExceeded that `client_stop` (the client's deadline) did not cause.
  virtual absl::Status ExplainLimit(const absl::Status& status,
                                    const common::Termination& client_stop) const = 0;
};

}  // namespace taskseq::server
