#pragma once

/// @file
/// Files of the on-disk cache: written atomically (a temporary file, then a rename) with a
/// checksum, so a crash mid-write leaves the old file or none, and a corrupt or truncated
/// file is recognised and ignored, never trusted.

#include <filesystem>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace taskseq::server {

/// Writes `bytes` with a checksum to `path` atomically (creating its folder).
absl::Status WriteCacheFile(const std::filesystem::path& path, const std::string& bytes);

/// Reads a file WriteCacheFile wrote. NotFound if absent, DataLoss if truncated or corrupt.
absl::StatusOr<std::string> ReadCacheFile(const std::filesystem::path& path);

}  // namespace taskseq::server
