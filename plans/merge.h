// Merging casebases with duplicate removal (dissertation §3.6.1, §6.1 item 3).
//
// After training, the cases that each successful trial retained are merged into one
// operationalized plan:
//
//   absl::StatusOr<Plan> merged = MergePlans({&trial1, &trial2, &trial3});
//
// Two cases are the same when plan, step, role, gridunit, rotation, opponent constellation
// (as a set of cells) and action sequence are equal, with every number compared at two
// decimals (rounded to the nearest hundredth, halves away from zero). Duplicates become
// one case whose success and failure counts are the sums; of a group of duplicates, the
// case with the smallest exact values is kept as the representative. Plan-level counts
// add too. Every input must have the same skeleton (name, rotation limit, steps and their
// conditions); otherwise kInvalidArgument says which input and step differ.
//
// The result does not depend on the order or grouping of the inputs: merge is commutative
// and associative, and its cases are written in a canonical order (by role, then by
// content). Merging a single plan removes its own duplicates.
#ifndef MURAL_PLANS_MERGE_H_
#define MURAL_PLANS_MERGE_H_

#include <string>
#include <vector>

#include "absl/strings/string_view.h"
#include "absl/status/statusor.h"
#include "plans/model.h"

namespace mural::plans {

// `names`, when given, labels the inputs in error messages (e.g. file names); otherwise
// they are "input 1", "input 2", ...
absl::StatusOr<Plan> MergePlans(const std::vector<const Plan*>& plans,
                                const std::vector<std::string>& names = {});

// True when `a` and `b` are duplicates in the sense above (regardless of counts).
bool SameCase(const Case& a, const Case& b);

}  // namespace mural::plans

#endif  // MURAL_PLANS_MERGE_H_
