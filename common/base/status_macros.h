#pragma once

#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define ORCHARD_STATUS_CONCAT_INNER(a, b) a##b
#define ORCHARD_STATUS_CONCAT(a, b) ORCHARD_STATUS_CONCAT_INNER(a, b)

// Returns the status from the enclosing function when `expr` is not OK.
#define ORCHARD_RETURN_IF_ERROR(expr)                  \
  do {                                                 \
    ::absl::Status _orchard_status = (expr);           \
    if (!_orchard_status.ok()) return _orchard_status; \
  } while (0)

// `lhs = value of expr`, or returns its status from the enclosing function.
#define ORCHARD_ASSIGN_OR_RETURN(lhs, expr) \
  ORCHARD_ASSIGN_OR_RETURN_IMPL(ORCHARD_STATUS_CONCAT(_orchard_statusor_, __LINE__), lhs, expr)

#define ORCHARD_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                  \
  if (!tmp.ok()) return tmp.status();                 \
  lhs = std::move(tmp).value()
