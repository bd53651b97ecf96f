#pragma once

/// @file
/// The Planner service in this process, reached over an in-process channel: the CLI's
/// default, so ad hoc jobs run the same code as the server with no server to start.

#include <filesystem>
#include <memory>

#include <grpcpp/grpcpp.h>

#include "server/planner_service.h"

namespace taskseq::client {

/// The default cache folder: $XDG_CACHE_HOME/taskseq, else ~/.cache/taskseq; empty when
/// neither is set (memory only).
std::filesystem::path DefaultCacheDir();

/// A service and an in-process gRPC server for it.
class LocalPlanner {
 public:
  explicit LocalPlanner(server::ServiceOptions options);
  ~LocalPlanner();

  /// The channel to the service.
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }

  server::PlannerService& service() { return *service_; }

 private:
  std::unique_ptr<server::PlannerService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
};

}  // namespace taskseq::client
