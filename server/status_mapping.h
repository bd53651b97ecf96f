#pragma once

/// @file
/// The one place where core errors (absl::Status) become gRPC statuses, and back (for our
/// clients). The codes share their numbering; the message, which names the field, is kept.

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace taskseq::server {

/// The gRPC status of a core error.
grpc::Status ToGrpcStatus(const absl::Status& status);

/// The core error of a gRPC status.
absl::Status FromGrpcStatus(const grpc::Status& status);

}  // namespace taskseq::server
