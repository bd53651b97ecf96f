#pragma once

/// @file
/// A guard before the XML parsers (TinyXML, urdfdom), which recurse once per nesting level:
/// a file nested tens of thousands of elements deep overflows the stack. Robot files nest a
/// handful of levels, so a deep one is refused before any parser sees it.

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace taskseq::model {

/// Deepest element nesting a URDF or SRDF may have (theirs is under ten).
inline constexpr int kMaxXmlDepth = 100;

/// InvalidArgument, starting with `what`, when elements in `xml` nest deeper than
/// `max_depth`. Comments, CDATA, declarations and quoted attribute values are skipped; text
/// too broken to scan is left for the parser to refuse.
absl::Status CheckXmlNesting(absl::string_view xml, absl::string_view what,
                             int max_depth = kMaxXmlDepth);

}  // namespace taskseq::model
