#pragma once

/// @file
/// Content hashes: the ids of robots and workspaces, so the same content gets the same id
/// on every server and after every restart.

#include <string>

#include <google/protobuf/message.h>
#include "absl/strings/string_view.h"

namespace taskseq::server {

/// The SHA-256 digest of `bytes`: 32 raw bytes.
std::string Sha256(absl::string_view bytes);

/// The first 128 bits of SHA-256(`bytes`) as 32 hex digits: ids that replicas sharing a
/// cache agree on and that no one can make collide.
std::string ContentHash(absl::string_view bytes);

/// ContentHash of the message's deterministic serialisation (map keys sorted).
std::string MessageHash(const google::protobuf::Message& message);

}  // namespace taskseq::server
