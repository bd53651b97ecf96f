#include "client/planner_client.h"

#include <chrono>
#include <fstream>
#include <sstream>

#include <condition_variable>
#include <mutex>
#include <optional>

#include <grpcpp/generic/generic_stub.h>

#include "absl/strings/str_cat.h"
#include "api/status_mapping.h"

namespace taskseq::client {

namespace {

// grpc.health.v1 messages by hand (Debian ships no generated health stubs): field 1 is the
// service name in the request and the status enum in the response.
std::string EncodeHealthRequest(const std::string& service) {
  std::string out;
  if (service.empty()) return out;
  out.push_back(0x0a);
  out.push_back(static_cast<char>(service.size()));
  out += service;
  return out;
}

}  // namespace

absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const Connection& connection) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  args.SetMaxSendMessageSize(-1);
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!connection.tls_ca.empty()) {
    std::ifstream in(connection.tls_ca);
    if (!in) {
      return absl::NotFoundError(absl::StrCat("--tls-ca ", connection.tls_ca, ": cannot read it"));
    }
    std::stringstream pem;
    pem << in.rdbuf();
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = pem.str();
    credentials = grpc::SslCredentials(ssl);
  }
  return grpc::CreateCustomChannel(connection.address, credentials, args);
}

PlannerClient::PlannerClient(std::shared_ptr<grpc::Channel> channel, std::string token)
    : channel_(std::move(channel)),
      stub_(v1::Planner::NewStub(channel_)),
      token_(std::move(token)) {}

std::unique_ptr<grpc::ClientContext> PlannerClient::NewContext(double timeout_s) const {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!token_.empty()) context->AddMetadata("authorization", "Bearer " + token_);
  if (timeout_s > 0) {
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::microseconds(static_cast<long>(timeout_s * 1e6)));
  }
  return context;
}

absl::StatusOr<v1::SolveResult> PlannerClient::Solve(
    const v1::SolveJob& job, const std::function<void(const v1::SolveEvent&)>& on_event,
    double timeout_s, int batch) {
  auto context = NewContext(timeout_s);
  auto stream = stub_->Solve(context.get());
  v1::SolveRequest first;
  *first.mutable_job() = job;
  first.mutable_job()->clear_tasks();
  const int n = job.tasks_size();
  int sent = std::min(n, batch);
  for (int i = 0; i < sent; ++i) *first.mutable_job()->add_tasks() = job.tasks(i);
  bool open = stream->Write(first);
  while (open && sent < n) {
    v1::SolveRequest more;
    for (int i = sent; i < std::min(n, sent + batch); ++i) {
      *more.mutable_tasks()->add_tasks() = job.tasks(i);
    }
    sent = std::min(n, sent + batch);
    open = stream->Write(more);
  }
  stream->WritesDone();
  std::optional<v1::SolveResult> result;
  v1::SolveEvent event;
  while (stream->Read(&event)) {
    if (on_event) on_event(event);
    if (event.has_result()) result = event.result();
  }
  const grpc::Status status = stream->Finish();
  if (!status.ok()) return api::FromGrpcStatus(status);
  if (!result) return absl::InternalError("solve: the server ended the stream without a result");
  return *std::move(result);
}

absl::StatusOr<v1::UploadRobotResponse> PlannerClient::UploadRobot(const v1::RobotUpload& upload) {
  auto context = NewContext();
  v1::UploadRobotResponse response;
  const grpc::Status status = stub_->UploadRobot(context.get(), upload, &response);
  if (!status.ok()) return api::FromGrpcStatus(status);
  return response;
}

absl::StatusOr<v1::Workspace> PlannerClient::CreateWorkspace(
    const v1::CreateWorkspaceRequest& request,
    const std::function<void(const v1::Progress&)>& on_progress) {
  auto context = NewContext();
  auto reader = stub_->CreateWorkspace(context.get(), request);
  v1::WorkspaceEvent event;
  std::optional<v1::Workspace> workspace;
  while (reader->Read(&event)) {
    if (event.has_progress() && on_progress) on_progress(event.progress());
    if (event.has_workspace()) workspace = event.workspace();
  }
  const grpc::Status status = reader->Finish();
  if (!status.ok()) return api::FromGrpcStatus(status);
  if (!workspace) return absl::InternalError("workspace: the server sent none");
  return *std::move(workspace);
}

absl::StatusOr<v1::Workspace> PlannerClient::GetWorkspace(const std::string& id) {
  auto context = NewContext();
  v1::GetWorkspaceRequest request;
  request.set_workspace_id(id);
  v1::Workspace response;
  const grpc::Status status = stub_->GetWorkspace(context.get(), request, &response);
  if (!status.ok()) return api::FromGrpcStatus(status);
  return response;
}

absl::StatusOr<std::vector<v1::Workspace>> PlannerClient::ListWorkspaces() {
  auto context = NewContext();
  v1::ListWorkspacesResponse response;
  const grpc::Status status = stub_->ListWorkspaces(context.get(), {}, &response);
  if (!status.ok()) return api::FromGrpcStatus(status);
  return std::vector<v1::Workspace>(response.workspaces().begin(), response.workspaces().end());
}

absl::Status PlannerClient::DeleteWorkspace(const std::string& id) {
  auto context = NewContext();
  v1::DeleteWorkspaceRequest request;
  request.set_workspace_id(id);
  v1::DeleteWorkspaceResponse response;
  return api::FromGrpcStatus(stub_->DeleteWorkspace(context.get(), request, &response));
}

absl::StatusOr<v1::ServerInfo> PlannerClient::GetServerInfo() {
  auto context = NewContext();
  v1::ServerInfo response;
  const grpc::Status status = stub_->GetServerInfo(context.get(), {}, &response);
  if (!status.ok()) return api::FromGrpcStatus(status);
  return response;
}

absl::StatusOr<std::string> PlannerClient::Health(const std::string& service) {
  grpc::GenericStub generic(channel_);
  auto context = NewContext(5.0);
  grpc::ByteBuffer request;
  {
    const std::string bytes = EncodeHealthRequest(service);
    const grpc::Slice slice(bytes);
    request = grpc::ByteBuffer(&slice, 1);
  }
  grpc::ByteBuffer response;
  std::mutex mutex;
  std::condition_variable done_cv;
  bool done = false;
  grpc::Status status;
  generic.UnaryCall(context.get(), "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                    &response, [&](grpc::Status s) {
                      const std::lock_guard<std::mutex> lock(mutex);
                      status = std::move(s);
                      done = true;
                      done_cv.notify_one();
                    });
  std::unique_lock<std::mutex> lock(mutex);
  done_cv.wait(lock, [&] { return done; });
  if (!status.ok()) return api::FromGrpcStatus(status);
  std::vector<grpc::Slice> slices;
  response.Dump(&slices);
  std::string bytes;
  for (const auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  // HealthCheckResponse { ServingStatus status = 1; }: 0 unknown, 1 serving, 2 not serving.
  const int value = bytes.size() >= 2 && bytes[0] == 0x08 ? bytes[1] : 0;
  switch (value) {
    case 1:
      return std::string("SERVING");
    case 2:
      return std::string("NOT_SERVING");
    case 3:
      return std::string("SERVICE_UNKNOWN");
    default:
      return std::string("UNKNOWN");
  }
}

}  // namespace taskseq::client
