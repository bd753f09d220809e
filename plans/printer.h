// The canonical MuRAL-PL text of a plan: one form for every plan, so that
// PrintPlan(ParsePlan(x)) is a fixed point and plans can be content-hashed.
//
//   std::string text = PrintPlan(plan);
//   std::string version = PlanHash(plan);  // "sha256:6f1c..."
//
// The form reads like Appendix B: two-space indentation, one section per line, closing
// parentheses on their own line with an ";; end ..." comment, case fields always written
// in the order gridunit, success, failure, rotation, opponent-constellation,
// action-sequence. Numbers are written in the shortest form that reads back to the same
// double ("1.5", "-69.4121", "120"), so printing loses nothing.
#ifndef MURAL_PLANS_PRINTER_H_
#define MURAL_PLANS_PRINTER_H_

#include <string>
#include <vector>

#include "plans/model.h"

namespace mural::plans {

std::string PrintPlan(const Plan& plan);

// Appends the canonical form of one number.
void AppendNumber(double value, std::string* out);
std::string FormatNumber(double value);
// Appends " ARG" for each argument as the printer writes them (symbols as they are,
// numbers in canonical form): for one-line renderings of conditions and actions.
void AppendArgs(const std::vector<Arg>& args, std::string* out);

// "sha256:" + lowercase hex SHA-256 of PrintPlan(plan).
std::string PlanHash(const Plan& plan);
// The same of a plan already printed: PlanHash(p) == TextHash(PrintPlan(p)).
std::string TextHash(const std::string& printed);

}  // namespace mural::plans

#endif  // MURAL_PLANS_PRINTER_H_
