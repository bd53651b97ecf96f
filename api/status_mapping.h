#pragma once

/// @file
/// The one place where core errors (absl::Status) become gRPC statuses, and back (for our
/// clients). The codes share their numbering; the message, which names the field, is kept.

#include <cstddef>
#include <string>

#include <grpcpp/support/status.h>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace taskseq::api {

/// Longest status message sent, in bytes. gRPC carries it in a header (8 KiB by default,
/// percent-encoded), and a message can echo what a client sent, such as a 1 MiB name.
inline constexpr size_t kMaxStatusMessageBytes = 1024;

/// `message` when it fits kMaxStatusMessageBytes, else its start and end around a note of
/// how many bytes were left out; never splits a UTF-8 character.
std::string CapStatusMessage(absl::string_view message);

/// The gRPC status of a core error, its message capped by CapStatusMessage.
grpc::Status ToGrpcStatus(const absl::Status& status);

/// The core error of a gRPC status.
absl::Status FromGrpcStatus(const grpc::Status& status);

}  // namespace taskseq::api
