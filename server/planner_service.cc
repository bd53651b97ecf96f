#include "server/planner_service.h"

#include <algorithm>
#include <chrono>
#include <random>
#include <system_error>
#include <thread>
#include <utility>

#include <spdlog/spdlog.h>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "api/job_files.h"
#include "api/status_mapping.h"
#include "api/workspace_spec.h"
#include "core/common/status_macros.h"
#include "server/bearer_token.h"
#include "server/cell_assembly.h"
#include "server/job.h"
#include "server/solve_progress.h"
#include "server/solve_session.h"

namespace taskseq::server {

namespace {

// One log line per request: id, method, status, time.
class RequestLog {
 public:
  RequestLog(std::string id, const char* method)
      : id_(std::move(id)), method_(method), start_(std::chrono::steady_clock::now()) {}

  grpc::Status Done(const absl::Status& status) const {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_)
            .count();
    spdlog::info("{} {} {} {:.1f} ms{}{}", id_, method_, absl::StatusCodeToString(status.code()),
                 ms, status.ok() ? "" : ": ", std::string(status.message()));
    return api::ToGrpcStatus(status);
  }

 private:
  std::string id_;
  const char* method_;
  std::chrono::steady_clock::time_point start_;
};

// A thread running `body`, or ResourceExhausted when the system has none to give (its
// process or container limit on threads is reached): the caller's request is refused, not
// thrown into gRPC.
absl::StatusOr<std::thread> StartThread(std::function<void()> body, const char* request) {
  try {
    return std::thread(std::move(body));
  } catch (const std::system_error& e) {
    return absl::ResourceExhaustedError(
        absl::StrCat("server: the system has no thread to give this ", request, " (", e.what(),
                     "): its process or container limit on threads is reached; try again later"));
  }
}

// Trips a Termination when the call is cancelled (synchronous methods have no callback).
class CancelWatcher {
 public:
  CancelWatcher(grpc::ServerContext* context, const common::Termination& stop) {
    absl::StatusOr<std::thread> thread = StartThread(
        [this, context, stop] {
          while (!done_.load()) {
            if (context->IsCancelled()) {
              stop.Cancel();
              return;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
          }
        },
        "call");
    if (thread.ok()) {
      thread_ = *std::move(thread);
    } else {
      started_ = thread.status();
    }
  }
  ~CancelWatcher() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
  }
  CancelWatcher(const CancelWatcher&) = delete;
  CancelWatcher& operator=(const CancelWatcher&) = delete;

  /// OK when it watches the call; else why it could not.
  const absl::Status& started() const { return started_; }

 private:
  std::atomic<bool> done_{false};
  std::thread thread_;
  absl::Status started_;
};

// A peer's address without its port ("ipv4:10.0.0.5:41234" -> "ipv4:10.0.0.5"): streams
// from one host count together whatever port each uses.
std::string ClientAddress(const std::string& peer) {
  if (!absl::StartsWith(peer, "ipv4:") && !absl::StartsWith(peer, "ipv6:")) return peer;
  const size_t colon = peer.rfind(':');
  return colon > 4 ? peer.substr(0, colon) : peer;
}

// 32 random bits as 8 hex digits: request and job ids are unique across restarts and
// replicas (a counter alone restarts at 1), and the log's lines of one run share them.
std::string RandomInstanceId() {
  std::random_device random;
  return absl::StrFormat("%08x", random());
}

ModelCache::Options CacheOptions(const ServiceOptions& options) {
  ModelCache::Options cache = options.cache;
  cache.max_build_bytes = options.max_job_memory_bytes;
  return cache;
}

}  // namespace

PlannerService::PlannerService(ServiceOptions options)
    : options_(std::move(options)),
      instance_id_(RandomInstanceId()),
      cache_(CacheOptions(options_)),
      admission_(options_.max_concurrent, options_.max_queue) {}

PlannerService::~PlannerService() {
  // A session's worker may outlive its call, and it uses this service: wait for the last.
  // Every stage polls its stop, so once cancelled they end promptly.
  CancelAll();
  {
    std::unique_lock<std::mutex> lock(sessions_mutex_);
    sessions_changed_.wait(lock, [&] { return sessions_.empty(); });
  }
  JoinEndedWorkers();
}

std::string PlannerService::NextRequestId() {
  return absl::StrFormat("%s-%06d", instance_id_, next_id_.fetch_add(1));
}

absl::Status PlannerService::Authorize(const grpc::ServerContextBase& context) const {
  return CheckBearerToken(context.client_metadata(), options_.auth_token);
}

absl::Status PlannerService::CheckRequestSize(size_t bytes) const {
  // Memory per byte sent, measured: a 100,000-task planar job, 3.1 MiB as sent, grows the
  // server's peak by 48 MiB before the core's first stage (gRPC's buffers, the message as
  // parsed, and its tasks converted for the core).
  constexpr double kMemoryPerByteSent = 16.0;
  const double limit = options_.max_job_memory_bytes;
  if (!(limit > 0.0) || kMemoryPerByteSent * static_cast<double>(bytes) <= limit) {
    return absl::OkStatus();
  }
  return absl::ResourceExhaustedError(absl::StrFormat(
      "request: the job is %.1f MiB as sent; the server needs about %g times that to read and "
      "convert it, over this job's limit of %.0f MiB (--max-job-memory-mb)",
      static_cast<double>(bytes) / 1048576.0, kMemoryPerByteSent, limit / 1048576.0));
}

absl::Status PlannerService::CheckResultSize(size_t bytes) const {
  const size_t limit = options_.max_message_bytes;
  if (limit == 0 || bytes <= limit) return absl::OkStatus();
  return absl::ResourceExhaustedError(
      absl::StrFormat("result: %d bytes, more than this server sends in one message (%d bytes: "
                      "--max-message-mb)",
                      bytes, limit));
}

absl::Status PlannerService::CheckModelRoot(const std::string& field) const {
  if (!options_.model_root.empty()) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(field,
                   ": this server reads no files (it has no model root); send the robot as "
                   "robot.upload or robot.robot_id"));
}

absl::StatusOr<PreparedJob> PlannerService::PrepareJob(v1::SolveJob job) {
  PreparedJob out;
  const bool names_robot = job.robot().model_case() != v1::Robot::MODEL_NOT_SET;
  const std::string robot_field = job.robot().has_urdf() ? "robot.urdf" : "robot.upload";
  if (job.robot().has_urdf() || !job.scene_path().empty()) {
    TASKSEQ_RETURN_IF_ERROR(
        CheckModelRoot(job.robot().has_urdf() ? "robot.urdf.path" : "scene_path"));
    TASKSEQ_RETURN_IF_ERROR(api::InlineJobFiles(job, options_.model_root, /*confine=*/true));
  }
  if (!job.workspace_id().empty()) {
    if (names_robot || job.obstacles_size() > 0 || job.joint_limits_size() > 0) {
      return absl::InvalidArgumentError(
          "workspace_id: the workspace gives robot, obstacles and joint limits; give them "
          "there, not in the job");
    }
    TASKSEQ_ASSIGN_OR_RETURN(out.workspace, cache_.FindWorkspace(job.workspace_id()));
  } else {
    TASKSEQ_ASSIGN_OR_RETURN(out.workspace,
                             cache_.OpenWorkspace(api::WorkspaceSpecOf(job), robot_field));
  }
  TASKSEQ_ASSIGN_OR_RETURN(out.options, ToOptions(job.options()));
  out.options.memory_limit_bytes = options_.max_job_memory_bytes;
  TASKSEQ_ASSIGN_OR_RETURN(out.problem, ToProblem(job, out.workspace->cell()));
  out.name = JobName(job);
  const std::string& robot_id = out.workspace->spec().robot().robot_id();
  if (!robot_id.empty()) {
    TASKSEQ_ASSIGN_OR_RETURN(auto robot, cache_.GetRobot(robot_id));
    out.notes = robot->model.warnings;
    out.notes.push_back(robot->description);
  }
  return out;
}

grpc::Status PlannerService::UploadRobot(grpc::ServerContext* context,
                                         const v1::RobotUpload* request,
                                         v1::UploadRobotResponse* response) {
  const RequestLog log(NextRequestId(), "UploadRobot");
  if (auto auth = Authorize(*context); !auth.ok()) return log.Done(auth);
  auto id = cache_.PutRobot(*request);
  if (!id.ok()) return log.Done(id.status());
  auto robot = cache_.GetRobot(*id);
  if (!robot.ok()) return log.Done(robot.status());
  response->set_robot_id(*id);
  response->set_description((*robot)->description);
  for (const std::string& w : (*robot)->model.warnings) response->add_warnings(w);
  return log.Done(absl::OkStatus());
}

grpc::Status PlannerService::CreateWorkspace(grpc::ServerContext* context,
                                             const v1::CreateWorkspaceRequest* request,
                                             grpc::ServerWriter<v1::WorkspaceEvent>* writer) {
  const RequestLog log(NextRequestId(), "CreateWorkspace");
  if (auto auth = Authorize(*context); !auth.ok()) return log.Done(auth);
  v1::CreateWorkspaceRequest spec = *request;
  const std::string robot_field = spec.robot().has_urdf() ? "robot.urdf" : "robot.upload";
  if (spec.robot().has_urdf()) {
    if (auto root = CheckModelRoot("robot.urdf.path"); !root.ok()) return log.Done(root);
    auto upload = api::ReadRobotFiles(spec.robot().urdf(), options_.model_root, /*confine=*/true);
    if (!upload.ok()) return log.Done(upload.status());
    *spec.mutable_robot()->mutable_upload() = *std::move(upload);
  }
  // Building a workspace is a job like a solve: it holds a slot, and its clock counts the
  // model loading too.
  if (absl::Status admitted = admission_.Acquire([&] { return context->IsCancelled(); });
      !admitted.ok()) {
    return log.Done(admitted);
  }
  const AdmissionSlot slot(admission_);
  const common::Termination stop = WithJobTimeLimit({});
  const CancelWatcher watcher(context, stop);
  if (!watcher.started().ok()) return log.Done(watcher.started());
  auto workspace = cache_.OpenWorkspace(spec, robot_field);
  if (!workspace.ok()) return log.Done(workspace.status());
  std::mutex write_mutex;
  auto last = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  SolveProgress converter(/*revision=*/0);
  const common::ProgressSink progress = [&](const common::ProgressEvent& e) {
    const std::lock_guard<std::mutex> lock(write_mutex);
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::milliseconds(50)) return;
    last = now;
    v1::WorkspaceEvent event;
    *event.mutable_progress() = converter.Next(e);
    writer->Write(event);
  };
  const absl::Status built = cache_.EnsureRoadmap(**workspace, stop, progress);
  if (!built.ok()) return log.Done(ExplainLimit(built, {}));
  v1::WorkspaceEvent event;
  *event.mutable_workspace() = (*workspace)->Describe();
  {
    const std::lock_guard<std::mutex> lock(write_mutex);
    writer->Write(event);
  }
  return log.Done(absl::OkStatus());
}

grpc::Status PlannerService::GetWorkspace(grpc::ServerContext* context,
                                          const v1::GetWorkspaceRequest* request,
                                          v1::Workspace* response) {
  const RequestLog log(NextRequestId(), "GetWorkspace");
  if (auto auth = Authorize(*context); !auth.ok()) return log.Done(auth);
  auto workspace = cache_.FindWorkspace(request->workspace_id());
  if (!workspace.ok()) return log.Done(workspace.status());
  // A workspace back from disk may not have its roadmap read yet: read a stored one, but
  // never build one in a unary call (roadmap_built tells; a solve or CreateWorkspace builds).
  cache_.LoadStoredRoadmap(**workspace);
  *response = (*workspace)->Describe(/*with_obstacles=*/true);
  return log.Done(absl::OkStatus());
}

grpc::Status PlannerService::ListWorkspaces(grpc::ServerContext* context,
                                            const v1::ListWorkspacesRequest* /*request*/,
                                            v1::ListWorkspacesResponse* response) {
  const RequestLog log(NextRequestId(), "ListWorkspaces");
  if (auto auth = Authorize(*context); !auth.ok()) return log.Done(auth);
  for (v1::Workspace& w : cache_.ListWorkspaces()) *response->add_workspaces() = std::move(w);
  return log.Done(absl::OkStatus());
}

grpc::Status PlannerService::DeleteWorkspace(grpc::ServerContext* context,
                                             const v1::DeleteWorkspaceRequest* request,
                                             v1::DeleteWorkspaceResponse* /*response*/) {
  const RequestLog log(NextRequestId(), "DeleteWorkspace");
  if (auto auth = Authorize(*context); !auth.ok()) return log.Done(auth);
  return log.Done(cache_.DeleteWorkspace(request->workspace_id()));
}

grpc::Status PlannerService::GetServerInfo(grpc::ServerContext* context,
                                           const v1::GetServerInfoRequest* /*request*/,
                                           v1::ServerInfo* response) {
  if (auto auth = Authorize(*context); !auth.ok()) return api::ToGrpcStatus(auth);
  response->set_version(options_.version);
  *response->mutable_cache() = cache_.Info();
  response->set_running_solves(admission_.running());
  response->set_queued_solves(admission_.queued());
  response->set_max_concurrent(admission_.max_running());
  response->set_max_queue(admission_.max_queued());
  response->set_solves_completed(solves_completed_.load());
  return grpc::Status::OK;
}

grpc::ServerBidiReactor<v1::SolveRequest, v1::SolveEvent>* PlannerService::Solve(
    grpc::CallbackServerContext* context) {
  return new SolveSession(*this, context);
}

absl::Status PlannerService::SolveStarted(const void* session, const common::Termination& stop,
                                          const std::string& peer) {
  const std::string client = ClientAddress(peer);
  const std::lock_guard<std::mutex> lock(sessions_mutex_);
  int open = 0;
  int from_client = 0;
  for (const SessionEntry& s : sessions_) {
    if (!s.call_open) continue;
    ++open;
    if (s.client == client) ++from_client;
  }
  sessions_.push_back({session, stop, std::nullopt, client, true});
  if (open >= options_.max_streams) {
    return absl::ResourceExhaustedError(
        absl::StrCat("server: ", open, " Solve streams open, the most it takes (--max-streams)"));
  }
  if (from_client >= options_.max_streams_per_client) {
    return absl::ResourceExhaustedError(
        absl::StrCat("server: ", from_client, " Solve streams open from ", client,
                     ", the most it takes from one client (--max-streams-per-client)"));
  }
  return absl::OkStatus();
}

void PlannerService::WatchStop(const void* session, const common::Termination& stop) {
  const std::lock_guard<std::mutex> lock(sessions_mutex_);
  for (SessionEntry& s : sessions_) {
    if (s.session == session) s.stop = stop;
  }
}

absl::Status PlannerService::StartWorker(const void* session, std::function<void()> work) {
  JoinEndedWorkers();
  // Started under the lock: the worker's own SolveEnded then finds its thread registered.
  const std::lock_guard<std::mutex> lock(sessions_mutex_);
  absl::StatusOr<std::thread> worker = StartThread(std::move(work), "solve");
  if (!worker.ok()) return worker.status();
  workers_.emplace(session, *std::move(worker));
  return absl::OkStatus();
}

void PlannerService::JoinEndedWorkers() {
  std::vector<std::thread> ended;
  {
    const std::lock_guard<std::mutex> lock(sessions_mutex_);
    ended.swap(ended_workers_);
  }
  for (std::thread& worker : ended) worker.join();
}

void PlannerService::CallEnded(const void* session) {
  const std::lock_guard<std::mutex> lock(sessions_mutex_);
  for (SessionEntry& s : sessions_) {
    if (s.session != session) continue;
    s.call_open = false;
    if (!s.stopping_since) s.stopping_since = std::chrono::steady_clock::now();
  }
}

void PlannerService::SolveEnded(const void* session) {
  const std::lock_guard<std::mutex> lock(sessions_mutex_);
  if (auto worker = workers_.find(session); worker != workers_.end()) {
    ended_workers_.push_back(std::move(worker->second));
    workers_.erase(worker);
  }
  sessions_.erase(std::remove_if(sessions_.begin(), sessions_.end(),
                                 [&](const SessionEntry& s) { return s.session == session; }),
                  sessions_.end());
  sessions_changed_.notify_all();
}

bool PlannerService::WaitForSessions(std::chrono::steady_clock::time_point deadline) {
  {
    std::unique_lock<std::mutex> lock(sessions_mutex_);
    if (!sessions_changed_.wait_until(lock, deadline, [&] { return sessions_.empty(); })) {
      return false;
    }
  }
  // Every session has ended: each worker has at most its session's deletion left.
  JoinEndedWorkers();
  return true;
}

int PlannerService::StuckSolves(double seconds) {
  const auto now = std::chrono::steady_clock::now();
  const auto before = now - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(seconds));
  const std::lock_guard<std::mutex> lock(sessions_mutex_);
  int stuck = 0;
  for (SessionEntry& s : sessions_) {
    if (!s.stopping_since && s.stop.ShouldStop()) s.stopping_since = now;
    if (s.stopping_since && *s.stopping_since < before) ++stuck;
  }
  return stuck;
}

common::Termination PlannerService::WithJobTimeLimit(const common::Termination& stop) const {
  if (!(options_.max_job_seconds > 0.0)) return stop;
  return common::Termination::Any(stop, common::Termination::After(options_.max_job_seconds));
}

absl::Status PlannerService::ExplainLimit(const absl::Status& status,
                                          const common::Termination& client_stop) const {
  if (status.code() != absl::StatusCode::kDeadlineExceeded || client_stop.ShouldStop() ||
      !(options_.max_job_seconds > 0.0)) {
    return status;
  }
  return absl::DeadlineExceededError(absl::StrCat(status.message(), " (this server allows ",
                                                  options_.max_job_seconds,
                                                  " s per job: --max-job-s)"));
}

void PlannerService::CancelAll() {
  const std::lock_guard<std::mutex> lock(sessions_mutex_);
  for (const SessionEntry& s : sessions_) s.stop.Cancel();
}

}  // namespace taskseq::server
