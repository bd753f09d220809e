// Reading MuRAL-PL text (dissertation Fig. 4.4, Appendices A and B) into the plan model.
//
//   absl::StatusOr<Plan> plan = ParsePlanFile("plans/library/givengo.mpl");
//   if (!plan.ok()) std::cerr << plan.status().message() << "\n";
//   // -> "givengo.mpl:80:1: error: expected ')' to close (step ...) opened at 57:3, found end of
//   input"
//
// Parsing is two passes: ReadPlanSyntax checks the shape of the text (parentheses,
// keywords, which values are numbers or integers) and builds the model; ValidatePlan
// (validate.h) checks its meaning. ParsePlan does both. Every error is
// "FILE:LINE:COL: error: WHAT", and a text with any error yields no plan at all.
//
// Bounds: input larger than ParseOptions::max_bytes is refused before reading it; tokens
// are at most 128 bytes; the grammar has a fixed nesting depth, so deeply nested input
// fails at its first unexpected '(' without recursion. Time and memory are linear in the
// input. Thread-safe: no shared state.
#ifndef MURAL_PLANS_PARSER_H_
#define MURAL_PLANS_PARSER_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "plans/model.h"

namespace mural::plans {

struct ParseOptions {
  // Larger inputs get kResourceExhausted. 64 MiB holds ~200k cases of Appendix B's size;
  // the model needs roughly 20x the text in memory.
  size_t max_bytes = size_t{64} << 20;
};

// Shape only; no semantic checks. `filename` is used in error messages.
absl::StatusOr<Plan> ReadPlanSyntax(absl::string_view text, absl::string_view filename,
                                    const ParseOptions& options = {});

// Shape and meaning: ReadPlanSyntax then ValidatePlan.
absl::StatusOr<Plan> ParsePlan(absl::string_view text, absl::string_view filename = "<input>",
                               const ParseOptions& options = {});

// Reads (base/read_file.h: a regular file of at most options.max_bytes, else its error
// naming the path: kNotFound, kPermissionDenied, kFailedPrecondition for a directory or a
// FIFO, kResourceExhausted) and parses a file.
absl::StatusOr<Plan> ParsePlanFile(const std::string& path, const ParseOptions& options = {});

}  // namespace mural::plans

#endif  // MURAL_PLANS_PARSER_H_
