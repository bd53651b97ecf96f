#include "server/solve_session.h"

#include <algorithm>
#include <chrono>
#include <iterator>
#include <memory>
#include <new>
#include <set>
#include <utility>

#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "api/status_mapping.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"
#include "server/job.h"
#include "server/solve_progress.h"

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

// Applies one update to `tasks`: removes, then adds. It is checked whole before it changes
// anything, so a bad update leaves `tasks` as they were.
absl::Status ApplyUpdate(const v1::TaskUpdate& update, std::vector<sequencing::Task>& tasks) {
  std::set<std::string> known;
  for (const sequencing::Task& t : tasks) known.insert(t.id);
  for (int i = 0; i < update.remove_size(); ++i) {
    if (known.count(update.remove(i)) == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("update.remove[", i, "]: no task '", update.remove(i), "'"));
    }
  }
  const std::set<std::string> remove(update.remove().begin(), update.remove().end());
  TASKSEQ_ASSIGN_OR_RETURN(std::vector<sequencing::Task> added,
                           ToTasks(update.add(), "update.add"));
  std::set<std::string> ids;
  for (const sequencing::Task& t : tasks) {
    if (remove.count(t.id) == 0) ids.insert(t.id);
  }
  for (size_t i = 0; i < added.size(); ++i) {
    const std::string& id = added[i].id;
    if (id == "home") {
      return absl::InvalidArgumentError(absl::StrCat("update.add[", i, "].id: 'home' is reserved"));
    }
    if (!ids.insert(id).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("update.add[", i, "].id: duplicate id '", id,
                       "' (to replace a task, remove its id in the same update)"));
    }
  }
  if (ids.empty()) {
    return absl::InvalidArgumentError(
        "update.remove: it would remove every task; a job needs at least one (cancel the solve "
        "instead)");
  }
  if (ids.size() > kMaxTasks) {
    return absl::ResourceExhaustedError(absl::StrCat("update.add: more than ", kMaxTasks,
                                                     " tasks, at most ", kMaxTasks, " per job"));
  }
  std::erase_if(tasks, [&](const sequencing::Task& t) { return remove.count(t.id) > 0; });
  tasks.insert(tasks.end(), std::make_move_iterator(added.begin()),
               std::make_move_iterator(added.end()));
  return absl::OkStatus();
}

}  // namespace

SolveSession::SolveSession(SolveHost& service, grpc::CallbackServerContext* context)
    : service_(service),
      context_(context),
      request_id_(service.NextRequestId()),
      start_(std::chrono::steady_clock::now()),
      stop_(TerminationOf(*context)),
      last_activity_(start_) {
  const absl::Status opened = service_.SolveStarted(this, stop_, context->peer());
  absl::Status status = service_.Authorize(*context);
  if (status.ok()) status = opened;
  if (!status.ok()) {
    End(status);
    return;
  }
  // Reactions run on other gRPC threads, handed the call by means ThreadSanitizer cannot
  // see (gRPC is not instrumented); taking mutex_, as they do, orders this constructor first.
  const std::lock_guard<std::mutex> lock(mutex_);
  ++holders_;
  // The worker holds the session (Release); its thread is the service's, which joins it
  // once the session has ended.
  if (absl::Status started = service_.StartWorker(this, [this] { Work(); }); !started.ok()) {
    --holders_;  // No worker: gRPC's OnDone releases the session.
    EndLocked(started);
    return;
  }
  StartRead(&request_);
}

void SolveSession::OnReadDone(bool ok) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (end_requested_) return;
  last_activity_ = std::chrono::steady_clock::now();
  if (!ok) {
    half_closed_ = true;
    // A cancelled call (or one gRPC ended, as for a message over its size limit) also ends
    // its reads: say so, not that the job never came.
    if (context_->IsCancelled()) {
      EndLocked(CallCancelledStatus());
    } else if (!got_job_) {
      EndLocked(absl::InvalidArgumentError("request: the stream ended before the job came"));
    } else {
      start_requested_ = true;
    }
    changed_.notify_all();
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
      if (start_requested_) return invalid("request.tasks: the solve has started; send an update");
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
      start_requested_ = true;
      break;
    case v1::SolveRequest::kUpdate:
      (start_requested_ ? pending_ : early_)
          .push_back({++updates_read_, std::move(*request_.mutable_update())});
      break;
    case v1::SolveRequest::kCancel:
      return EndLocked(absl::CancelledError("solve: cancelled by the client"));
    default:
      return invalid("request: an empty message (job, tasks, start, update or cancel)");
  }
  changed_.notify_all();
  StartRead(&request_);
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
  prepared_ = {};  // The workspace is not held past the solves.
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
  TASKSEQ_RETURN_IF_ERROR(WaitForStart());
  // From the start on, the job is the worker's alone: the reader adds no tasks to it.
  v1::SolveJob job;
  std::vector<NumberedUpdate> early;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    job = std::move(job_);
    early.swap(early_);
  }
  // Options are checked before the job queues (a bad one is refused at once); the model is
  // loaded once admitted, on the job's clock: loading, the cell, the roadmap and the stages
  // all count against the server's per-job limit, and hold one slot.
  TASKSEQ_RETURN_IF_ERROR(ToOptions(job.options()).status());
  const Seconds queue_clock;
  TASKSEQ_RETURN_IF_ERROR(Admit(1, job.tasks_size()));
  v1::SolveEvent result;
  {
    const AdmissionSlot slot(service_.admission());
    const double queued_s = queue_clock.Elapsed();
    const common::Termination job_stop = service_.WithJobTimeLimit(stop_);
    service_.WatchStop(this, job_stop);

    // Loading the robot and building its cell, and the roadmap below, are part of the first
    // result's timings: they are what a cold job spends before the method's stages.
    ColdStart cold;
    const Seconds model_clock;
    TASKSEQ_ASSIGN_OR_RETURN(prepared_, service_.PrepareJob(std::move(job)));
    cold.model_s = model_clock.Elapsed();
    TASKSEQ_RETURN_IF_ERROR(service_.ExplainLimit(common::StopStatus(job_stop, "model"), stop_));
    {
      v1::SolveEvent event;
      v1::SolveStarted* started = event.mutable_started();
      started->set_workspace_id(prepared_.workspace->id());
      for (const std::string& note : prepared_.notes) started->add_notes(note);
      started->set_queued_seconds(queued_s);
      Send(std::move(event), false);
    }
    if (!early.empty()) ApplyUpdates(std::move(early));
    // One progress for the roadmap and the stages: its overall fraction spans both.
    const common::ProgressSink progress = Progress(1);
    const Seconds roadmap_clock;
    TASKSEQ_RETURN_IF_ERROR(
        service_.ExplainLimit(service_.cache().EnsureRoadmap(*prepared_.workspace, job_stop,
                                                             progress, &cold.roadmap_cached),
                              stop_));
    cold.roadmap_s = roadmap_clock.Elapsed();
    TASKSEQ_ASSIGN_OR_RETURN(result, SolveRevision(1, job_stop, progress, cold));
  }
  SendResult(std::move(result));
  // Between results the session holds no slot: an open stream costs other clients nothing.
  for (int revision = 2;; ++revision) {
    TASKSEQ_ASSIGN_OR_RETURN(const bool updated, WaitForUpdates());
    if (!updated) return absl::OkStatus();
    TASKSEQ_RETURN_IF_ERROR(Admit(revision, static_cast<int>(prepared_.problem.tasks.size())));
    {
      const AdmissionSlot slot(service_.admission());
      const common::Termination job_stop = service_.WithJobTimeLimit(stop_);
      service_.WatchStop(this, job_stop);
      TASKSEQ_ASSIGN_OR_RETURN(result,
                               SolveRevision(revision, job_stop, Progress(revision), std::nullopt));
    }
    SendResult(std::move(result));
  }
}

void SolveSession::SendResult(v1::SolveEvent result) {
  // Idle, the session's stop is its call's: a job time limit passing now is no stuck solve.
  service_.WatchStop(this, stop_);
  {
    // The idle time starts once the solve is done, on a loaded machine too.
    const std::lock_guard<std::mutex> lock(mutex_);
    last_activity_ = std::chrono::steady_clock::now();
  }
  // Sent once its slot is free: a client that has the result may count on the slot.
  Send(std::move(result), false);
  service_.cache().Trim();
}

common::ProgressSink SolveSession::Progress(int revision) {
  auto converter = std::make_shared<SolveProgress>(revision);
  return [this, converter](const common::ProgressEvent& e) {
    v1::SolveEvent event;
    *event.mutable_progress() = converter->Next(e);
    Send(std::move(event), true);
  };
}

bool SolveSession::WaitWhileActive(std::unique_lock<std::mutex>& lock,
                                   const std::function<bool()>& ready) {
  const auto idle_limit = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(service_.idle_stream_seconds()));
  while (!ready()) {
    const auto until = last_activity_ + idle_limit;
    if (std::chrono::steady_clock::now() >= until) return false;
    changed_.wait_until(lock, until);
  }
  return true;
}

absl::Status SolveSession::IdleError(const char* when) const {
  return absl::DeadlineExceededError(
      absl::StrFormat("solve: the stream was idle %g s %s (--idle-stream-s)",
                      service_.idle_stream_seconds(), when));
}

absl::Status SolveSession::WaitForStart() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!WaitWhileActive(lock, [&] { return start_requested_ || end_requested_; })) {
    return IdleError("before its solve started");
  }
  // An ended call already has its status; what this returns is not used.
  if (end_requested_) return absl::CancelledError("solve: ended");
  return absl::OkStatus();
}

absl::StatusOr<bool> SolveSession::WaitForUpdates() {
  while (true) {
    std::vector<NumberedUpdate> updates;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (!WaitWhileActive(lock,
                           [&] { return !pending_.empty() || half_closed_ || end_requested_; })) {
        return IdleError("after its last result");
      }
      if (end_requested_) return absl::CancelledError("solve: ended");
      if (pending_.empty()) return false;
      updates.swap(pending_);
    }
    if (ApplyUpdates(std::move(updates)) > 0) return true;
  }
}

absl::Status SolveSession::Admit(int revision, int tasks) {
  const bool first = revision == 1;
  const auto queued = [&](int position) {
    v1::SolveEvent event;
    if (first) {
      v1::SolveAccepted* accepted = event.mutable_accepted();
      accepted->set_job_id(request_id_);
      accepted->set_queue_position(position);
      accepted->set_tasks(tasks);
    } else {
      v1::Progress* progress = event.mutable_progress();
      progress->set_stage("queued");
      progress->set_message(absl::StrCat("place ", position, " in the queue"));
      progress->set_revision(revision);
    }
    Send(std::move(event), false);
  };
  bool told = false;
  absl::Status admitted = service_.admission().Acquire([&] { return stop_.ShouldStop(); },
                                                       [&](int position) {
                                                         told = true;
                                                         queued(position);
                                                       });
  if (!admitted.ok()) {
    if (stop_.Check() == common::StopReason::kBudget) {
      return absl::DeadlineExceededError("solve: the deadline passed while it was queued");
    }
    return admitted;
  }
  if (first && !told) queued(0);
  return absl::OkStatus();
}

absl::StatusOr<v1::SolveEvent> SolveSession::SolveRevision(int revision,
                                                           const common::Termination& job_stop,
                                                           const common::ProgressSink& progress,
                                                           const std::optional<ColdStart>& cold) {
  const Workspace& workspace = *prepared_.workspace;
  sequencing::Problem& problem = prepared_.problem;
  problem.roadmap = workspace.roadmap();
  // An update is solved as a fresh solve of its tasks would be: its tour is that one (never
  // worse for the history behind it), and the workspace's roadmap and legs make it quick.
  problem.leg_cache = &workspace.legs();
  auto result = sequencing::Solve(problem, prepared_.options, job_stop, progress);
  if (!result.ok()) return service_.ExplainLimit(result.status(), stop_);
  if (cold) {
    result->timings.insert(result->timings.begin(), {"model", cold->model_s});
    sequencing::AddStageTime(result->timings, "roadmap", cold->roadmap_s);
  }
  v1::SolveResult out = ToProtoResult(prepared_.name, prepared_.options.method, *result);
  out.set_revision(revision);
  out.mutable_stats()->set_roadmap_cached(!cold || cold->roadmap_cached);
  if (!out.unreachable().empty()) {
    v1::SolveEvent warning;
    *warning.mutable_unreachable()->mutable_tasks() = out.unreachable();
    Send(std::move(warning), false);
  }
  v1::SolveEvent event;
  *event.mutable_result() = std::move(out);
  TASKSEQ_RETURN_IF_ERROR(service_.CheckResultSize(event.ByteSizeLong()));
  return event;
}

int SolveSession::ApplyUpdates(std::vector<NumberedUpdate> updates) {
  int applied = 0;
  for (NumberedUpdate& numbered : updates) {
    const absl::Status status = ApplyUpdate(numbered.update, prepared_.problem.tasks);
    if (status.ok()) {
      ++applied;
      continue;
    }
    v1::SolveEvent event;
    v1::UpdateRejected* rejected = event.mutable_update_rejected();
    rejected->set_update(numbered.number);
    rejected->set_message(api::CapStatusMessage(std::string(status.message())));
    spdlog::info("{} Solve update {} rejected: {}", request_id_, numbered.number,
                 rejected->message());
    Send(std::move(event), false);
  }
  return applied;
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
  Finish(api::ToGrpcStatus(end_status_));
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
