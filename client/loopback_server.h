#pragma once

/// @file
/// A real Planner server in this process on a loopback TCP port (127.0.0.1, any free port),
/// and clients of it: what tests and benchmarks run against.

#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include "client/planner_client.h"
#include "server/planner_service.h"

namespace taskseq::client {

/// Starts on construction, stops on destruction.
class LoopbackServer {
 public:
  explicit LoopbackServer(
      server::ServiceOptions options,
      std::shared_ptr<grpc::ServerCredentials> credentials = grpc::InsecureServerCredentials())
      : service_(std::make_unique<server::PlannerService>(std::move(options))) {
    grpc::EnableDefaultHealthCheckService(true);
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", std::move(credentials), &port_);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
  }
  ~LoopbackServer() { Stop(); }

  /// Shuts down (cancelling calls still open after `grace_ms`).
  void Stop(int grace_ms = 0) {
    if (server_ == nullptr) return;
    server_->Shutdown(std::chrono::system_clock::now() + std::chrono::milliseconds(grace_ms));
    server_->Wait();
    service_->Persist();
    server_.reset();
  }

  /// "127.0.0.1:PORT".
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  int port() const { return port_; }
  server::PlannerService& service() { return *service_; }

  /// A client over a fresh loopback channel.
  std::unique_ptr<PlannerClient> Client(const std::string& token = "") const {
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(-1);
    return std::make_unique<PlannerClient>(
        grpc::CreateCustomChannel(address(), grpc::InsecureChannelCredentials(), args), token);
  }

 private:
  std::unique_ptr<server::PlannerService> service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
};

}  // namespace taskseq::client
