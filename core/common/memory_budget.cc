#include "core/common/memory_budget.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace taskseq::common {

namespace {

std::string Mebibytes(double bytes) {
  if (!std::isfinite(bytes)) return "an unbounded amount";
  const double mib = bytes / (1024.0 * 1024.0);
  // Small limits (tests, tight cells) keep a decimal so that two values never read alike.
  if (mib < 10.0) return absl::StrFormat("%.1f MiB", std::ceil(mib * 10.0) / 10.0);
  return absl::StrCat(std::llround(std::ceil(mib)), " MiB");
}

}  // namespace

absl::Status MemoryBudget::Charge(double bytes, std::string_view what) {
  // NaN would pass every comparison below: count it as unbounded.
  bytes = std::isnan(bytes) ? std::numeric_limits<double>::infinity() : std::max(0.0, bytes);
  if (limit_bytes_ > 0.0 && !(used_bytes_ + bytes <= limit_bytes_)) {
    const std::string in_use =
        used_bytes_ > 0.0
            ? absl::StrCat(" more than the ", Mebibytes(used_bytes_), " already in use")
            : std::string();
    return absl::ResourceExhaustedError(
        absl::StrCat("memory: ", std::string(what), " would need about ", Mebibytes(bytes), in_use,
                     ", over this job's limit of ", Mebibytes(limit_bytes_)));
  }
  used_bytes_ += bytes;
  peak_bytes_ = std::max(peak_bytes_, used_bytes_);
  return absl::OkStatus();
}

void MemoryBudget::Release(double bytes) { used_bytes_ = std::max(0.0, used_bytes_ - bytes); }

absl::StatusOr<ScopedCharge> ScopedCharge::Make(MemoryBudget& memory, double bytes,
                                                std::string_view what) {
  const absl::Status status = memory.Charge(bytes, what);
  if (!status.ok()) return status;
  return ScopedCharge(memory, bytes);
}

ScopedCharge& ScopedCharge::operator=(ScopedCharge&& other) noexcept {
  if (this != &other) {
    if (memory_ != nullptr) memory_->Release(bytes_);
    memory_ = std::exchange(other.memory_, nullptr);
    bytes_ = other.bytes_;
  }
  return *this;
}

ScopedCharge::~ScopedCharge() {
  if (memory_ != nullptr) memory_->Release(bytes_);
}

}  // namespace taskseq::common
