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

// Generalization of continuous arguments (§6.1 item 3): "divide the region around a given
// player into grids and consider all values that fall within a grid as similar". With
// generalize_grid > 0, two cases whose action sequences are type-identical are duplicates
// when every point argument search chose (dribble-ball waypoints, goto-position's point)
// falls in the same generalize_grid-metre cell, a waypoint in the cell of the one before it
// counting once; the other numbers still compare at two decimals. Region arguments
// (goto-area, pass-ball-to-area) are the step's own region copied from its postcondition, not
// a search result, and compare as before. The merged case is a real member of its group
// (the representative below), never a cell centre, so a dribble still ends where the
// search found the step's region. Cells are a partition, so this is an equivalence and the
// merge stays commutative and associative. A grid that is negative or not finite is
// kInvalidArgument.
struct MergeOptions {
  double generalize_grid = 0;  // metres; 0: the dissertation's plain merge
};

// `names`, when given, labels the inputs in error messages (e.g. file names); otherwise
// they are "input 1", "input 2", ...
absl::StatusOr<Plan> MergePlans(const std::vector<const Plan*>& plans,
                                const std::vector<std::string>& names = {},
                                const MergeOptions& options = {});

// The same, consuming its inputs: cases move into the result instead of being copied.
// The coordinator's path, where trial results are owned and not needed afterwards.
absl::StatusOr<Plan> MergeOwnedPlans(std::vector<Plan>&& plans,
                                     const std::vector<std::string>& names = {},
                                     const MergeOptions& options = {});

// True when `a` and `b` are duplicates in the sense above (regardless of counts).
bool SameCase(const Case& a, const Case& b);

}  // namespace mural::plans

#endif  // MURAL_PLANS_MERGE_H_
