#pragma once

/// @file
/// Content hashes: the ids of robots and workspaces, so the same content gets the same id
/// on every server and after every restart.

#include <cstdint>
#include <string>

#include <google/protobuf/message.h>
#include "absl/strings/string_view.h"

namespace taskseq::server {

/// 128 bits of `bytes` as 32 hex digits (two independent 64-bit hashes: FNV-1a and a
/// multiply-xorshift). Not cryptographic: ids, not signatures.
std::string ContentHash(absl::string_view bytes);

/// ContentHash of the message's deterministic serialisation (map keys sorted).
std::string MessageHash(const google::protobuf::Message& message);

/// 64-bit FNV-1a (the checksum of cache files).
uint64_t Fnv1a64(absl::string_view bytes);

}  // namespace taskseq::server
