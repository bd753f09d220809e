// Fuzzes the MuRAL-PL parser: no input may crash, leak or hang it, and every input it
// accepts must survive the printer, the proto mirror and merge unchanged.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "plans/merge.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "plans/proto_convert.h"

namespace {

void Require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace mural::plans;
  const std::string text(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<Plan> plan = ParsePlan(text, "fuzz.mpl");
  if (!plan.ok()) {
    Require(!plan.status().message().empty(), "an error has a message");
    return 0;
  }
  const std::string printed = PrintPlan(*plan);
  absl::StatusOr<Plan> again = ParsePlan(printed, "printed.mpl");
  Require(again.ok(), "the canonical form parses");
  Require(*again == *plan, "print then parse gives the same plan");
  Require(PrintPlan(*again) == printed, "the canonical form is a fixed point");

  absl::StatusOr<Plan> from_wire = FromProto(ToProto(*plan));
  Require(from_wire.ok() && *from_wire == *plan, "the proto mirror is lossless");

  absl::StatusOr<Plan> merged = MergePlans({&*plan});
  Require(merged.ok(), "a valid plan merges with itself");
  Require(merged->CaseCount() <= plan->CaseCount(), "merge never adds cases");
  Require(ParsePlan(PrintPlan(*merged), "merged.mpl").ok(), "a merged plan is valid");
  return 0;
}
