#pragma once

/// @file
/// Reading a whole file that a request named, safely: only a regular file (never a FIFO,
/// device or folder, which can block or never end), no larger than a bound given by the
/// caller, and never a path with a NUL byte (which the system would cut short).

#include <cstddef>
#include <filesystem>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace taskseq::common {

/// Whether a symbolic link as the path's last part is followed.
enum class FinalLink { kFollow, kRefuse };

/// The bytes of the regular file at `path`, at most `max_bytes` of them. Errors start with
/// `what` (e.g. "scene_path 'cell.json'"): NotFound when it does not exist; InvalidArgument
/// when it is not a regular file, is larger than `max_bytes`, or its path holds a NUL, and
/// with FinalLink::kRefuse when it is a link (checked by the open itself, so a link planted
/// between a check and the read cannot be followed).
absl::StatusOr<std::string> ReadRegularFile(const std::filesystem::path& path, size_t max_bytes,
                                            absl::string_view what,
                                            FinalLink final_link = FinalLink::kFollow);

}  // namespace taskseq::common
