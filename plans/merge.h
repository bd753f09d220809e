// Merging casebases with duplicate removal (dissertation §3.6.1, §6.1 item 3).
//
// After training, the cases that each successful trial retained are merged into one
// operationalized plan:
//
//   absl::StatusOr<Plan> merged = MergePlans({&trial1, &trial2, &trial3});
//
// Two cases are the same when plan, step, role, gridunit, rotation, opponent constellation
// (as a multiset of cells: order does not matter) and action sequence are equal, with every number
// compared at two decimals (rounded to the nearest hundredth, halves away from zero). Duplicates
// become one case whose success and failure counts are the sums; of a group of duplicates, the case
// with the smallest exact values is kept as the representative. Plan-level counts add too. Every
// input must have the same skeleton (name, rotation limit, steps and their conditions); otherwise
// kInvalidArgument says which input and step differ.
//
// The result does not depend on the order or grouping of the inputs: merge is commutative
// and associative, and its cases are written in a canonical order (by role, then by a
// fingerprint of their content that is the same on every machine). Merging a single plan
// removes its own duplicates. Cost: linear in the input cases (hashing), plus sorting the
// distinct ones.
#ifndef MURAL_PLANS_MERGE_H_
#define MURAL_PLANS_MERGE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "plans/model.h"

namespace mural::plans {

// `names`, when given, labels the inputs in error messages (e.g. file names); otherwise
// they are "input 1", "input 2", ...
absl::StatusOr<Plan> MergePlans(const std::vector<const Plan*>& plans,
                                const std::vector<std::string>& names = {});

// The same, consuming its inputs: cases move into the result instead of being copied.
// The coordinator's path, where trial results are owned and not needed afterwards.
absl::StatusOr<Plan> MergeOwnedPlans(std::vector<Plan>&& plans,
                                     const std::vector<std::string>& names = {});

// True when `a` and `b` are duplicates in the sense above (regardless of counts).
bool SameCase(const Case& a, const Case& b);

// Generalization of continuous arguments (§6.1 item 3): "divide the region around a given
// player into grids and consider all values that fall within a grid as similar". Every point
// argument of an action that search chose (dribble-ball waypoints, goto-position's point) is
// moved to the centre of its `grid`-metre cell, and a waypoint that lands in the cell of the one
// before it is dropped; a merge afterwards then makes one case of the type-identical sequences
// whose points share cells, their counts summed. Region arguments (goto-area,
// pass-ball-to-area) are left as they are: they are the step's own region, copied from its
// postcondition, not a search result, and moving their corners would aim the player elsewhere.
//
//   GeneralizeArguments(3.0, &plan);  // (dribble-ball-rel A 2.25 -0.75) -> (... 1.5 -1.5)
//
// `grid` must be finite and > 0 (kInvalidArgument otherwise, and the plan is unchanged).
// Idempotent, so generalizing and then merging is commutative and associative as a merge is.
absl::Status GeneralizeArguments(double grid, Plan* plan);

}  // namespace mural::plans

#endif  // MURAL_PLANS_MERGE_H_
