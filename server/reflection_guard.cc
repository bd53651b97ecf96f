#include "server/reflection_guard.h"

#include <grpcpp/server_context.h>
#include <spdlog/spdlog.h>

#include <string>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "server/bearer_token.h"

namespace taskseq::server {
namespace {

using grpc::experimental::InterceptionHookPoints;

/// Checks the token once the call's metadata has come, before the handler reads anything.
class ReflectionGuard : public grpc::experimental::Interceptor {
 public:
  ReflectionGuard(grpc::experimental::ServerRpcInfo* info, const std::string& token)
      : info_(info), token_(token) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_INITIAL_METADATA)) {
      const absl::Status status = CheckBearerToken(*methods->GetRecvInitialMetadata(), token_);
      if (!status.ok()) {
        spdlog::warn("{}: refused: {}", info_->method(), std::string(status.message()));
        info_->server_context()->TryCancel();
      }
    }
    methods->Proceed();
  }

 private:
  grpc::experimental::ServerRpcInfo* info_;
  const std::string& token_;
};

}  // namespace

grpc::experimental::Interceptor* ReflectionGuardFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  if (!absl::StartsWith(info->method(), "/grpc.reflection.")) return nullptr;
  return new ReflectionGuard(info, token_);
}

}  // namespace taskseq::server
