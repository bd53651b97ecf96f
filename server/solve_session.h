#pragma once

/// @file
/// One Solve call: a gRPC callback reactor that reads the job and its task batches, runs
/// the solve on a worker thread (admitted by the service), streams progress and results,
/// and keeps reading while it runs, so updates re-solve (warm from the last tour) and a
/// cancel message or a cancelled call stops the work.

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>
#include "absl/status/status.h"

#include "core/common/termination.h"
#include "server/planner_service.h"

namespace taskseq::server {

/// Deletes itself when both gRPC (OnDone) and its worker thread are done with it. gRPC's
/// threads never wait for the worker: a worker slow to stop holds only itself.
class SolveSession final : public grpc::ServerBidiReactor<v1::SolveRequest, v1::SolveEvent> {
 public:
  SolveSession(PlannerService& service, grpc::CallbackServerContext* context);

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;

 private:
  void StartWorkLocked();
  void Work();
  // Drops one of the session's two holders (gRPC's call, the worker); the last deletes it.
  void Release();
  // The stage the solve last reported ("model" before any), for an internal error's message.
  std::string CurrentStage();
  absl::Status RunSolves();
  absl::Status ApplyUpdates(std::vector<v1::TaskUpdate> updates);
  // Queues an event; a droppable one (progress) is coalesced or skipped when writes lag.
  void Send(v1::SolveEvent event, bool droppable);
  void End(const absl::Status& status);
  void EndLocked(const absl::Status& status);
  // Why gRPC ended the call: its deadline passed, or it was cancelled.
  absl::Status CallCancelledStatus() const;
  // Finishes the call with end_status_ (mutex_ held).
  void FinishLocked();

  PlannerService& service_;
  grpc::CallbackServerContext* const context_;
  const std::string request_id_;
  const std::chrono::steady_clock::time_point start_;
  common::Termination stop_;

  std::mutex mutex_;
  std::condition_variable changed_;
  v1::SolveRequest request_;  // read buffer
  bool got_job_ = false;
  bool working_ = false;
  bool half_closed_ = false;
  v1::SolveJob job_;
  std::vector<v1::TaskUpdate> early_;    // updates sent before the solve started
  std::vector<v1::TaskUpdate> pending_;  // updates to re-solve with after a result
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
};

}  // namespace taskseq::server
