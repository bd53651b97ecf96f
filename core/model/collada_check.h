#pragma once

/// @file
/// A guard before assimp's COLLADA importer, which trusts the file's numbers: in
/// fuzz_robot_upload a triangle list holding a word ("<p>arm 2</p>") made it allocate until
/// memory ran out, and an array whose `count` said 0 made it read through a null pointer.
/// Every numeric list must be numbers, and every count must agree with what the file holds.

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace taskseq::model {

/// InvalidArgument, starting with `what`, when `dae` is not well-formed XML, nests deeper
/// than kMaxXmlDepth, holds a non-number in a <p>, <vcount>, <v>, <h>, <int_array> or
/// <float_array>, has an array without a `count` or whose `count` is not its entries, an <accessor>
/// that names no array or reads past it, or a `count`, `stride` or `offset` that is not an
/// integer between 0 and the number of numbers in the file.
absl::Status CheckColladaNumbers(absl::string_view dae, absl::string_view what);

}  // namespace taskseq::model
