// The meaning checks of MuRAL-PL (§4.2.1, §4.2.2, Fig. 4.4), applied to a plan model
// whether it came from text or from the wire.
//
//   absl::Status s = ValidatePlan(plan, "givengo.mpl");
//
// Checked: known condition and action names with their arities and argument types;
// rotation-limit ranges; non-negative timeouts and counts; positive grid unit; roles named
// by conditions and actions exist in the step; each role appears once per condition set
// and the postcondition names the same roles as the precondition; a case's plan, step and
// role agree with where it sits, and its actions are the role's own; step numbers are
// unique and non-negative; goto targets exist.
//
// The error lists every problem found (at most kMaxReportedErrors), one per line, each as
// "FILE:LINE:COL: error: WHAT" when the element has a source location and as
// "FILE: error: step N, ...: WHAT" when it does not (a plan received as a proto).
#ifndef MURAL_PLANS_VALIDATE_H_
#define MURAL_PLANS_VALIDATE_H_

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "plans/model.h"

namespace mural::plans {

inline constexpr int kMaxReportedErrors = 20;

absl::Status ValidatePlan(const Plan& plan, absl::string_view filename = "<plan>");

// The vocabulary, for tools and tests: is `name` a known condition / action primitive?
bool IsKnownCondition(absl::string_view name);
bool IsKnownAction(absl::string_view name);

}  // namespace mural::plans

#endif  // MURAL_PLANS_VALIDATE_H_
