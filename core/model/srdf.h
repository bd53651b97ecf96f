#pragma once

/// @file
/// The part of an SRDF (MoveIt's semantic robot description) that collision checking uses:
/// the link pairs whose collisions are disabled.

#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace taskseq::model {

/// Every <disable_collisions link1="..." link2="..."/> pair. InvalidArgument with the line
/// for malformed XML or a pair missing a link name.
absl::StatusOr<std::vector<std::pair<std::string, std::string>>> ParseSrdfDisabledPairs(
    absl::string_view srdf_xml);

}  // namespace taskseq::model
