#include "server/solve_session.h"

#include <chrono>
#include <new>
#include <set>
#include <thread>
#include <utility>

#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"
#include "server/job.h"
#include "server/status_mapping.h"

namespace taskseq::server {

namespace {

// Progress events are throttled to this period per stage.
constexpr auto kProgressPeriod = std::chrono::milliseconds(50);

// Wall time since construction.
class Seconds {
 public:
  double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

common::Termination TerminationOf(const grpc::CallbackServerContext& context) {
  const auto deadline = context.deadline();
  if (deadline == std::chrono::system_clock::time_point::max()) return {};
  const auto left = deadline - std::chrono::system_clock::now();
  return common::Termination::AtDeadline(
      std::chrono::steady_clock::now() +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(left));
}

}  // namespace

SolveSession::SolveSession(PlannerService& service, grpc::CallbackServerContext* context)
    : service_(service),
      context_(context),
      request_id_(service.NextRequestId()),
      start_(std::chrono::steady_clock::now()),
      stop_(TerminationOf(*context)) {
  service_.SolveStarted(this, stop_);
  if (const absl::Status auth = service_.Authorize(*context); !auth.ok()) {
    End(auth);
    return;
  }
  // Reactions run on other gRPC threads, handed the call by means ThreadSanitizer cannot
  // see (gRPC is not instrumented); taking mutex_, as they do, orders this constructor first.
  const std::lock_guard<std::mutex> lock(mutex_);
  StartRead(&request_);
}

void SolveSession::OnReadDone(bool ok) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (end_requested_) return;
  if (!ok) {
    half_closed_ = true;
    changed_.notify_all();
    // A cancelled call (or one gRPC ended, as for a message over its size limit) also ends
    // its reads: say so, not that the job never came.
    if (context_->IsCancelled()) {
      EndLocked(CallCancelledStatus());
    } else if (!got_job_) {
      EndLocked(absl::InvalidArgumentError("request: the stream ended before the job came"));
    } else if (!working_) {
      StartWorkLocked();
    }
    return;
  }
  const auto invalid = [&](const std::string& message) {
    EndLocked(absl::InvalidArgumentError(message));
  };
  if (!got_job_ && !request_.has_job()) {
    return invalid("request: the first message must carry the job");
  }
  switch (request_.request_case()) {
    case v1::SolveRequest::kJob:
      if (got_job_) return invalid("request.job: the job came twice");
      got_job_ = true;
      job_ = std::move(*request_.mutable_job());
      if (absl::Status fits = service_.CheckRequestSize(job_.ByteSizeLong()); !fits.ok()) {
        return EndLocked(fits);
      }
      break;
    case v1::SolveRequest::kTasks:
      if (working_) return invalid("request.tasks: the solve has started; send an update");
      if (job_.tasks_size() + request_.tasks().tasks_size() > kMaxTasks) {
        return EndLocked(absl::ResourceExhaustedError(absl::StrCat(
            "tasks: more than ", kMaxTasks, " tasks, at most ", kMaxTasks, " per job")));
      }
      for (v1::Task& t : *request_.mutable_tasks()->mutable_tasks()) {
        *job_.add_tasks() = std::move(t);
      }
      if (absl::Status fits = service_.CheckRequestSize(job_.ByteSizeLong()); !fits.ok()) {
        return EndLocked(fits);
      }
      break;
    case v1::SolveRequest::kStart:
      if (!working_) StartWorkLocked();
      break;
    case v1::SolveRequest::kUpdate:
      (working_ ? pending_ : early_).push_back(std::move(*request_.mutable_update()));
      changed_.notify_all();
      break;
    case v1::SolveRequest::kCancel:
      return EndLocked(absl::CancelledError("solve: cancelled by the client"));
    default:
      return invalid("request: an empty message (job, tasks, start, update or cancel)");
  }
  StartRead(&request_);
}

void SolveSession::StartWorkLocked() {
  working_ = true;
  ++holders_;
  // Detached: the worker holds the session (Release), so no thread ever joins it.
  std::thread([this] { Work(); }).detach();
}

void SolveSession::Work() {
  absl::Status status;
  // Nothing may leave the thread: an exception would end the process, every solve with it.
  try {
    status = RunSolves();
  } catch (const std::bad_alloc&) {
    status = absl::ResourceExhaustedError(
        absl::StrCat("solve: out of memory in stage '", CurrentStage(), "'"));
  } catch (const std::exception& e) {
    status = absl::InternalError(
        absl::StrCat("solve: internal error in stage '", CurrentStage(), "': ", e.what()));
  }
  End(status);
  Release();
}

std::string SolveSession::CurrentStage() {
  const std::lock_guard<std::mutex> lock(mutex_);
  return last_stage_.empty() ? "model" : last_stage_;
}

void SolveSession::Release() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (--holders_ > 0) return;
  }
  service_.SolveEnded(this);
  delete this;
}

absl::Status SolveSession::RunSolves() {
  v1::SolveJob job;
  std::vector<v1::TaskUpdate> early;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    job = job_;
    early.swap(early_);
  }
  // Options are checked before the job queues (a bad one is refused at once); the model is
  // loaded once admitted, on the job's clock: loading, the cell, the roadmap and the stages
  // all count against the server's per-job limit, and hold one slot.
  TASKSEQ_RETURN_IF_ERROR(ToOptions(job.options()).status());
  absl::Status admitted = service_.admission().Acquire([&] { return stop_.ShouldStop(); });
  if (!admitted.ok()) {
    if (stop_.Check() == common::StopReason::kBudget) {
      return absl::DeadlineExceededError("solve: the deadline passed while it was queued");
    }
    return admitted;
  }
  const AdmissionSlot slot(service_.admission());
  const common::Termination job_stop = service_.WithJobTimeLimit(stop_);
  service_.SolveRunning(this, job_stop);

  // Loading the robot and building its cell, and the roadmap below, are part of the first
  // result's timings: they are what a cold job spends before the method's stages.
  const Seconds model_clock;
  TASKSEQ_ASSIGN_OR_RETURN(PreparedJob prepared, service_.PrepareJob(std::move(job)));
  const double model_s = model_clock.Elapsed();
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    job_ = prepared.job;
  }
  if (!early.empty()) TASKSEQ_RETURN_IF_ERROR(ApplyUpdates(std::move(early)));
  TASKSEQ_RETURN_IF_ERROR(service_.ExplainLimit(common::StopStatus(job_stop, "model"), stop_));

  Workspace& workspace = *prepared.workspace;
  {
    v1::SolveEvent event;
    v1::SolveAccepted* accepted = event.mutable_accepted();
    accepted->set_job_id(request_id_);
    accepted->set_tasks(prepared.job.tasks_size());
    accepted->set_workspace_id(workspace.id());
    for (const std::string& note : prepared.notes) accepted->add_notes(note);
    Send(std::move(event), false);
  }
  const common::ProgressSink progress = [this](const common::ProgressEvent& e) {
    v1::SolveEvent event;
    *event.mutable_progress() = ToProtoProgress(e);
    Send(std::move(event), true);
  };
  bool roadmap_cached = false;
  const Seconds roadmap_clock;
  TASKSEQ_RETURN_IF_ERROR(service_.ExplainLimit(
      service_.cache().EnsureRoadmap(workspace, job_stop, progress, &roadmap_cached), stop_));
  const double roadmap_s = roadmap_clock.Elapsed();

  std::vector<std::string> warm_order;
  for (int revision = 1;; ++revision) {
    v1::SolveJob current;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      current = job_;
    }
    TASKSEQ_ASSIGN_OR_RETURN(sequencing::Problem problem, ToProblem(current, workspace.cell()));
    problem.roadmap = workspace.roadmap();
    problem.leg_cache = &workspace.legs();
    problem.warm_start_order = warm_order;
    auto result = sequencing::Solve(problem, prepared.options, job_stop, progress);
    if (!result.ok()) return service_.ExplainLimit(result.status(), stop_);
    if (revision == 1) {
      result->timings.insert(result->timings.begin(), {"model", model_s});
      sequencing::AddStageTime(result->timings, "roadmap", roadmap_s);
    }
    v1::SolveResult out = ToProtoResult(current.name().empty() ? "job" : current.name(),
                                        prepared.options.method, *result);
    out.set_revision(revision);
    out.mutable_stats()->set_roadmap_cached(roadmap_cached || revision > 1);
    if (!out.unreachable().empty()) {
      v1::SolveEvent warning;
      *warning.mutable_unreachable()->mutable_tasks() = out.unreachable();
      Send(std::move(warning), false);
    }
    warm_order.clear();
    for (const auto& s : out.stops()) warm_order.push_back(s.task_id());
    v1::SolveEvent event;
    *event.mutable_result() = std::move(out);
    TASKSEQ_RETURN_IF_ERROR(service_.CheckResultSize(event.ByteSizeLong()));
    Send(std::move(event), false);
    service_.cache().Trim();

    std::vector<v1::TaskUpdate> updates;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return !pending_.empty() || half_closed_ || end_requested_; });
      if (end_requested_) return absl::CancelledError("solve: cancelled");
      if (pending_.empty()) return absl::OkStatus();
      updates.swap(pending_);
    }
    TASKSEQ_RETURN_IF_ERROR(ApplyUpdates(std::move(updates)));
  }
}

absl::Status SolveSession::ApplyUpdates(std::vector<v1::TaskUpdate> updates) {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (v1::TaskUpdate& update : updates) {
    std::set<std::string> remove(update.remove().begin(), update.remove().end());
    std::set<std::string> known;
    for (const v1::Task& t : job_.tasks()) known.insert(t.id());
    for (int i = 0; i < update.remove_size(); ++i) {
      const std::string& id = update.remove(i);
      if (known.count(id) == 0) {
        return absl::NotFoundError(absl::StrCat("update.remove[", i, "]: no task '", id, "'"));
      }
    }
    auto* tasks = job_.mutable_tasks();
    tasks->erase(std::remove_if(tasks->begin(), tasks->end(),
                                [&](const v1::Task& t) { return remove.count(t.id()) > 0; }),
                 tasks->end());
    TASKSEQ_RETURN_IF_ERROR(ToTasks(update.add(), "update.add").status());
    for (int i = 0; i < update.add_size(); ++i) {
      if (update.add(i).id().empty()) {
        return absl::InvalidArgumentError(absl::StrCat("update.add[", i, "].id: required"));
      }
      *tasks->Add() = std::move(*update.mutable_add(i));
    }
    if (tasks->size() > kMaxTasks) {
      return absl::ResourceExhaustedError(absl::StrCat("update.add: more than ", kMaxTasks,
                                                       " tasks, at most ", kMaxTasks, " per job"));
    }
  }
  return absl::OkStatus();
}

void SolveSession::Send(v1::SolveEvent event, bool droppable) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (end_requested_ || write_failed_) return;
  if (droppable) {
    const auto now = std::chrono::steady_clock::now();
    const bool new_stage = event.progress().stage() != last_stage_;
    if (!new_stage && now - last_progress_ < kProgressPeriod) return;
    last_progress_ = now;
    last_stage_ = event.progress().stage();
    // A progress event still queued is stale: replace it.
    if (!outbox_.empty() && outbox_.back().has_progress()) {
      outbox_.back() = std::move(event);
      return;
    }
  }
  if (write_in_flight_) {
    outbox_.push_back(std::move(event));
    return;
  }
  writing_ = std::move(event);
  write_in_flight_ = true;
  StartWrite(&writing_);
}

void SolveSession::OnWriteDone(bool ok) {
  const std::lock_guard<std::mutex> lock(mutex_);
  write_in_flight_ = false;
  if (!ok) {
    write_failed_ = true;  // The client is gone.
    outbox_.clear();
    stop_.Cancel();
  }
  if (!outbox_.empty()) {
    writing_ = std::move(outbox_.front());
    outbox_.pop_front();
    write_in_flight_ = true;
    StartWrite(&writing_);
    return;
  }
  if (end_requested_ && !finished_) {
    FinishLocked();
  }
}

void SolveSession::OnCancel() {
  const std::lock_guard<std::mutex> lock(mutex_);
  // A call gRPC cancelled never delivered the status we may have finished it with (a read
  // can fail just before, as for a message over the size limit): log what the client saw.
  if (end_requested_) {
    end_status_ = CallCancelledStatus();
    return;
  }
  EndLocked(CallCancelledStatus());
}

absl::Status SolveSession::CallCancelledStatus() const {
  // gRPC cancels a call whose deadline passed too: say which it was. The client's own timer
  // usually fires first and its cancel arrives just before the deadline as the server has it.
  constexpr auto kDeadlineSlack = std::chrono::milliseconds(100);
  if (std::chrono::system_clock::now() + kDeadlineSlack >= context_->deadline()) {
    return absl::DeadlineExceededError("solve: the client's deadline passed");
  }
  return absl::CancelledError(
      "solve: the call was cancelled (by the client, or by gRPC for a message over "
      "--max-message-mb)");
}

void SolveSession::End(const absl::Status& status) {
  const std::lock_guard<std::mutex> lock(mutex_);
  EndLocked(status);
}

void SolveSession::EndLocked(const absl::Status& status) {
  if (end_requested_) return;
  end_requested_ = true;
  end_status_ = status;
  stop_.Cancel();  // Whatever still runs for this call stops.
  changed_.notify_all();
  if (!write_in_flight_ && !finished_) {
    FinishLocked();
  }
}

void SolveSession::FinishLocked() {
  finished_ = true;
  // Counted before the client can see the status, so that it then sees the count.
  if (end_status_.ok()) service_.CountCompleted();
  Finish(ToGrpcStatus(end_status_));
}

void SolveSession::OnDone() {
  // gRPC calls this after every other reaction; the lock makes that order visible to
  // ThreadSanitizer too, which does not see inside gRPC.
  absl::Status status;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    status = end_status_;
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  spdlog::info("{} Solve {} {:.1f} ms{}{}", request_id_, absl::StatusCodeToString(status.code()),
               ms, status.ok() ? "" : ": ", std::string(status.message()));
  service_.CallEnded(this);
  Release();
}

}  // namespace taskseq::server
