// MURAL_RETURN_IF_ERROR / MURAL_ASSIGN_OR_RETURN: the project's one pair of status macros.
// Abseil 20220623 (Debian bookworm) does not ship status_macros.h.
//
//   MURAL_RETURN_IF_ERROR(WriteFile(path, text));
//   MURAL_ASSIGN_OR_RETURN(Plan plan, ParsePlanFile(path));
#ifndef MURAL_BASE_STATUS_MACROS_H_
#define MURAL_BASE_STATUS_MACROS_H_

#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define MURAL_RETURN_IF_ERROR(expr)                \
  do {                                             \
    const ::absl::Status mural_status_ = (expr);   \
    if (!mural_status_.ok()) return mural_status_; \
  } while (false)

#define MURAL_STATUS_CONCAT_INNER_(a, b) a##b
#define MURAL_STATUS_CONCAT_(a, b) MURAL_STATUS_CONCAT_INNER_(a, b)

#define MURAL_ASSIGN_OR_RETURN(lhs, expr) \
  MURAL_ASSIGN_OR_RETURN_IMPL_(MURAL_STATUS_CONCAT_(mural_statusor_, __LINE__), lhs, expr)

#define MURAL_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, expr)  \
  auto statusor = (expr);                                  \
  if (!statusor.ok()) return std::move(statusor).status(); \
  lhs = std::move(statusor).value()

#endif  // MURAL_BASE_STATUS_MACROS_H_
