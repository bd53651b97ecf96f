#pragma once

/// @file
/// The taskseq core library: the four steps of the method, without any transport.

#include <string_view>

namespace taskseq {

/// The library version, "MAJOR.MINOR.PATCH".
std::string_view Version();

}  // namespace taskseq
