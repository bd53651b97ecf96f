#include "client/local_planner.h"

#include <cstdlib>

#include <grpcpp/health_check_service_interface.h>

#include "core/taskseq_core.h"
#include "server/planner_service.h"

namespace taskseq::client {

std::filesystem::path DefaultCacheDir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0') {
    return std::filesystem::path(xdg) / "taskseq";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    return std::filesystem::path(home) / ".cache" / "taskseq";
  }
  return {};
}

namespace {

server::ServiceOptions InProcessOptions(const LocalOptions& local) {
  server::ServiceOptions options;
  options.version = std::string(Version());
  options.cache.dir = local.cache_dir;
  options.cache.memory_budget_bytes = size_t{2} << 30;
  options.cache.read_collada = true;  // In process, the files are the user's own.
  options.max_concurrent = 1;
  options.max_job_memory_bytes = local.max_job_memory_bytes;
  options.max_job_seconds = local.max_job_seconds;
  return options;
}

}  // namespace

LocalPlanner::LocalPlanner(const LocalOptions& options)
    : service_(std::make_unique<server::PlannerService>(InProcessOptions(options))) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder builder;
  builder.RegisterService(service_.get());
  builder.SetMaxReceiveMessageSize(-1);
  builder.SetMaxSendMessageSize(-1);
  server_ = builder.BuildAndStart();
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  args.SetMaxSendMessageSize(-1);
  channel_ = server_->InProcessChannel(args);
}

LocalPlanner::~LocalPlanner() {
  server_->Shutdown();
  server_->Wait();
  service_->Persist();
}

}  // namespace taskseq::client
