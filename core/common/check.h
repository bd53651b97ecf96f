#pragma once

/// @file
/// Invariant checks. TASKSEQ_DEMAND aborts on a broken invariant in every build;
/// TASKSEQ_ASSERT only in debug builds. Neither is for input validation: bad input
/// becomes an absl::Status long before it could reach one of these.

#include <cstdio>
#include <cstdlib>

namespace taskseq::common::internal {

/// Prints the failed condition and where it failed, then aborts.
[[noreturn]] inline void Abort(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "taskseq: invariant failed: %s at %s:%d\n", condition, file, line);
  std::abort();
}

}  // namespace taskseq::common::internal

#define TASKSEQ_DEMAND(condition)                                         \
  do {                                                                    \
    if (!(condition)) {                                                   \
      ::taskseq::common::internal::Abort(#condition, __FILE__, __LINE__); \
    }                                                                     \
  } while (false)

#ifdef NDEBUG
#define TASKSEQ_ASSERT(condition) \
  do {                            \
  } while (false)
#else
#define TASKSEQ_ASSERT(condition) TASKSEQ_DEMAND(condition)
#endif
