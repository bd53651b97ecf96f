#pragma once

/// @file
/// One Solve call: a gRPC callback reactor that reads the job and its task batches, and a
/// worker thread that waits for the start, takes a slot from the service for each solve,
/// streams progress and results, and between results waits (holding no slot) for updates,
/// each solved as a fresh solve of the updated tasks would be (the workspace keeps it quick). A
/// cancel message, a cancelled call or a stream idle for the service's idle limit ends it.

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>
#include "absl/status/status.h"
#include "absl/status/statusor.h"

#include "core/common/progress.h"
#include "core/common/termination.h"
#include "server/solve_host.h"

namespace taskseq::server {

/// Deletes itself when both gRPC (OnDone) and its worker thread are done with it. gRPC's
/// threads never wait for the worker: a worker slow to stop holds only itself.
class SolveSession final : public grpc::ServerBidiReactor<v1::SolveRequest, v1::SolveEvent> {
 public:
  SolveSession(SolveHost& service, grpc::CallbackServerContext* context);

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

 private:
  // An update as the client sent it, numbered from 1 in the stream's order.
  struct NumberedUpdate {
    int number = 0;
    v1::TaskUpdate update;
  };
  // What a cold first solve spent before the method's stages, for its timings.
  struct ColdStart {
    double model_s = 0.0;
    double roadmap_s = 0.0;
    bool roadmap_cached = false;
  };

  void Work();
  // Drops one of the session's two holders (gRPC's call, the worker); the last deletes it.
  void Release();
  // The stage the solve last reported ("model" before any), for an internal error's message.
  std::string CurrentStage();
  absl::Status RunSolves();
  // Waits for the start (a start message, or the half-close after the job).
  absl::Status WaitForStart();
  // Waits for updates after a result and applies them: true when the job changed, false
  // when the client half-closed.
  absl::StatusOr<bool> WaitForUpdates();
  // Waits (mutex_ held by `lock`) until `ready` or the stream has been idle for the
  // service's limit; false on the latter.
  bool WaitWhileActive(std::unique_lock<std::mutex>& lock, const std::function<bool()>& ready);
  // The stream's idle limit passed: DeadlineExceeded naming the flag.
  absl::Status IdleError(const char* when) const;
  // Streams the core progress of the solve of `revision` as (droppable) progress events.
  common::ProgressSink Progress(int revision);
  // Takes a slot for the solve of `revision`, telling the client at once where it stands:
  // the first solve's `accepted` event (with its job's `tasks`), or an update's "queued"
  // progress when it must wait.
  absl::Status Admit(int revision, int tasks);
  // Solves the current job as `revision`: its result event, to send once the slot is free.
  absl::StatusOr<v1::SolveEvent> SolveRevision(int revision, const common::Termination& job_stop,
                                               const common::ProgressSink& progress,
                                               const std::optional<ColdStart>& cold);
  // Sends a solve's result, the session idle from now on.
  void SendResult(v1::SolveEvent result);
  // Applies each update to the job, or rejects it (an event naming the field) leaving the
  // job as it was; returns how many were applied.
  int ApplyUpdates(std::vector<NumberedUpdate> updates);
  // Queues an event; a droppable one (progress) is coalesced or skipped when writes lag.
  void Send(v1::SolveEvent event, bool droppable);
  void End(const absl::Status& status);
  void EndLocked(const absl::Status& status);
  // Why gRPC ended the call: its deadline passed, or it was cancelled.
  absl::Status CallCancelledStatus() const;
  // Finishes the call with end_status_ (mutex_ held).
  void FinishLocked();

  SolveHost& service_;
  grpc::CallbackServerContext* const context_;
  const std::string request_id_;
  const std::chrono::steady_clock::time_point start_;
  common::Termination stop_;

  std::mutex mutex_;
  std::condition_variable changed_;
  v1::SolveRequest request_;  // read buffer
  bool got_job_ = false;
  bool start_requested_ = false;
  bool half_closed_ = false;
  int updates_read_ = 0;
  // A message read, or a result sent: the stream's idle time counts from the later.
  std::chrono::steady_clock::time_point last_activity_;
  v1::SolveJob job_;                     // as read, until the solve starts
  std::vector<NumberedUpdate> early_;    // updates sent before the start
  std::vector<NumberedUpdate> pending_;  // updates to re-solve with after a result
  std::deque<v1::SolveEvent> outbox_;
  v1::SolveEvent writing_;
  bool write_in_flight_ = false;
  bool write_failed_ = false;
  bool end_requested_ = false;
  bool finished_ = false;
  absl::Status end_status_;
  std::chrono::steady_clock::time_point last_progress_;
  std::string last_stage_;
  int holders_ = 1;  // gRPC's call, and the worker while it runs

  // The worker's alone: the job once prepared, its updates applied.
  PreparedJob prepared_;
};

}  // namespace taskseq::server
