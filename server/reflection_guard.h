#pragma once

/// @file
/// Puts server reflection behind the bearer token (health stays open to probes).

#include <string>

#include <grpcpp/support/server_interceptor.h>

namespace taskseq::server {

/// Makes, for each reflection call, an interceptor that cancels the call before the
/// reflection service reads a request when the call lacks `token`, and logs why. Other calls
/// pass untouched. gRPC C++ lets a server interceptor cancel a call but not answer it with a
/// status, so such a client sees CANCELLED, not UNAUTHENTICATED.
class ReflectionGuardFactory : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  /// `token` must not be empty.
  explicit ReflectionGuardFactory(std::string token) : token_(std::move(token)) {}

  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override;

 private:
  std::string token_;
};

}  // namespace taskseq::server
