#include "client/local_planner.h"

#include <cstdlib>

#include <grpcpp/health_check_service_interface.h>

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

LocalPlanner::LocalPlanner(server::ServiceOptions options)
    : service_(std::make_unique<server::PlannerService>(std::move(options))) {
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
