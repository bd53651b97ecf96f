#pragma once

/// @file
/// One meaning for a tripped Termination everywhere: cancellation is Cancelled, a spent time
/// budget is DeadlineExceeded, each naming the work it stopped.

#include "absl/strings/string_view.h"

#include "absl/status/status.h"

#include "core/common/termination.h"

namespace taskseq::common {

/// OK for kNone; Cancelled ("<what>: cancelled") or DeadlineExceeded ("<what>: the deadline
/// passed") otherwise.
absl::Status StopStatus(StopReason reason, absl::string_view what);

/// StopStatus(stop.Check(), what).
absl::Status StopStatus(const Termination& stop, absl::string_view what);

}  // namespace taskseq::common
