#pragma once

/// @file
/// Files of the on-disk cache: written atomically (a temporary file, then a rename) with a
/// SHA-256 checksum, so a crash mid-write leaves the old file or none, and a corrupt or
/// truncated file is recognised and ignored, never trusted. The cache folder may be shared
/// (a volume): temporary names are unguessable and created exclusively, never through a
/// link, and reading refuses links and anything but a regular file.

#include <cstddef>
#include <filesystem>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace taskseq::server {

/// Writes `bytes` with a checksum to `path` atomically (creating its folder).
absl::Status WriteCacheFile(const std::filesystem::path& path, const std::string& bytes);

/// Reads a file WriteCacheFile wrote, of at most `max_bytes` of content. NotFound if
/// absent; DataLoss if truncated, corrupt, larger, a link or not a regular file.
absl::StatusOr<std::string> ReadCacheFile(const std::filesystem::path& path, size_t max_bytes);

}  // namespace taskseq::server
