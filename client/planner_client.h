#pragma once

/// @file
/// A client of the Planner service, over any channel: a remote server's, or the in-process
/// one of LocalPlanner. Errors come back as absl statuses with the server's message.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>
#include "absl/status/statusor.h"

#include "taskseq/v1/planner_service.grpc.pb.h"

namespace taskseq::client {

/// Where a remote server is and how to reach it.
struct Connection {
  std::string address;  ///< HOST:PORT; empty: the in-process service.
  std::string token;    ///< Bearer token, if the server wants one.
  std::string tls_ca;   ///< PEM file of the CA to trust; empty: plaintext.
};

/// A channel to `connection.address` (TLS when tls_ca is set).
absl::StatusOr<std::shared_ptr<grpc::Channel>> MakeChannel(const Connection& connection);

/// Thread-safe; one call per method invocation.
class PlannerClient {
 public:
  PlannerClient(std::shared_ptr<grpc::Channel> channel, std::string token = "");

  /// Streams `job` (tasks in batches of `batch` after the first message), half-closes, and
  /// returns the last result. `on_event` sees every event. `timeout_s` > 0 sets a deadline.
  absl::StatusOr<v1::SolveResult> Solve(const v1::SolveJob& job,
                                        const std::function<void(const v1::SolveEvent&)>& on_event,
                                        double timeout_s = 0, int batch = 1000);

  absl::StatusOr<v1::UploadRobotResponse> UploadRobot(const v1::RobotUpload& upload);
  absl::StatusOr<v1::Workspace> CreateWorkspace(
      const v1::CreateWorkspaceRequest& request,
      const std::function<void(const v1::Progress&)>& on_progress = {});
  absl::StatusOr<v1::Workspace> GetWorkspace(const std::string& id);
  absl::StatusOr<std::vector<v1::Workspace>> ListWorkspaces();
  absl::Status DeleteWorkspace(const std::string& id);
  absl::StatusOr<v1::ServerInfo> GetServerInfo();
  /// grpc.health.v1 status of `service` ("" for the server): "SERVING", ...
  absl::StatusOr<std::string> Health(const std::string& service = "");

  /// A context with the token and, if timeout_s > 0, a deadline.
  std::unique_ptr<grpc::ClientContext> NewContext(double timeout_s = 0) const;

  v1::Planner::Stub& stub() { return *stub_; }

 private:
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Planner::Stub> stub_;
  std::string token_;
};

}  // namespace taskseq::client
