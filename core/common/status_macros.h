#pragma once

/// @file
/// Early-return helpers for absl::Status and absl::StatusOr (abseil ships none).

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define TASKSEQ_STATUS_CONCAT_INNER(a, b) a##b
#define TASKSEQ_STATUS_CONCAT(a, b) TASKSEQ_STATUS_CONCAT_INNER(a, b)

/// Returns the status from the enclosing function when `expr` is not OK.
#define TASKSEQ_RETURN_IF_ERROR(expr)                  \
  do {                                                 \
    ::absl::Status taskseq_status_ = (expr);           \
    if (!taskseq_status_.ok()) return taskseq_status_; \
  } while (false)

// `lhs` is a declaration ("T x"), which parentheses would break.
// NOLINTBEGIN(bugprone-macro-parentheses)
#define TASKSEQ_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                  \
  if (!tmp.ok()) return tmp.status();                 \
  lhs = std::move(tmp).value()

/// `TASKSEQ_ASSIGN_OR_RETURN(T x, StatusOrExpr)`: assigns the value or returns the error.
#define TASKSEQ_ASSIGN_OR_RETURN(lhs, expr) \
  TASKSEQ_ASSIGN_OR_RETURN_IMPL(TASKSEQ_STATUS_CONCAT(taskseq_statusor_, __LINE__), lhs, expr)
// NOLINTEND(bugprone-macro-parentheses)
