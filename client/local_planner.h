#pragma once

/// @file
/// The Planner service in this process, reached over an in-process channel: the CLI's
/// default, so ad hoc jobs run the same code as the server with no server to start.

#include <filesystem>
#include <memory>

#include <grpcpp/grpcpp.h>

namespace taskseq::server {
class PlannerService;
}  // namespace taskseq::server

namespace taskseq::client {

/// The default cache folder: $XDG_CACHE_HOME/taskseq, else ~/.cache/taskseq; empty when
/// neither is set (memory only).
std::filesystem::path DefaultCacheDir();

/// What the in-process service may use. It runs one job at a time and reads the user's own
/// files, COLLADA meshes included.
struct LocalOptions {
  std::filesystem::path cache_dir;    ///< Empty: memory only.
  double max_job_memory_bytes = 0.0;  ///< Estimated memory a job may use; 0: any.
  double max_job_seconds = 0.0;       ///< 0: no limit.
};

/// A service and an in-process gRPC server for it.
class LocalPlanner {
 public:
  explicit LocalPlanner(const LocalOptions& options);
  ~LocalPlanner();

  /// The channel to the service.
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }

 private:
  std::unique_ptr<server::PlannerService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
};

}  // namespace taskseq::client
