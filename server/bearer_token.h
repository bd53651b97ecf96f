#pragma once

/// @file
/// The one check of a call's bearer token, for the Planner's RPCs and for reflection.

#include <map>
#include <string_view>

#include <grpcpp/support/string_ref.h>

#include "absl/status/status.h"

namespace taskseq::server {

/// OK when `token` is empty (no authentication) or `metadata` carries
/// "authorization: <scheme> <token>" with the scheme "bearer" in any case (RFC 7235);
/// Unauthenticated otherwise. The token is compared in constant time.
absl::Status CheckBearerToken(const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
                              std::string_view token);

}  // namespace taskseq::server
