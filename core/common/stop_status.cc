#include "core/common/stop_status.h"

#include "absl/strings/str_cat.h"

namespace taskseq::common {

absl::Status StopStatus(StopReason reason, absl::string_view what) {
  switch (reason) {
    case StopReason::kCancelled:
      return absl::CancelledError(absl::StrCat(what, ": cancelled"));
    case StopReason::kBudget:
      return absl::DeadlineExceededError(absl::StrCat(what, ": the deadline passed"));
    case StopReason::kNone:
      break;
  }
  return absl::OkStatus();
}

absl::Status StopStatus(const Termination& stop, absl::string_view what) {
  return StopStatus(stop.Check(), what);
}

}  // namespace taskseq::common
