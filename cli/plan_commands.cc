#include "cli/plan_commands.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "google/protobuf/util/json_util.h"
#include "plans/merge.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "plans/proto_convert.h"
#include "plans/stats.h"

namespace mural::cli {
namespace {

using plans::Plan;

void Report(const absl::Status& s) { std::cerr << s.message() << "\n"; }

int Check(const Args& args) {
  int code = kExitOk;
  for (const std::string& path : args.positional) {
    absl::StatusOr<Plan> plan = plans::ParsePlanFile(path);
    if (!plan.ok()) {
      Report(plan.status());
      code = std::max(code, ExitCodeFor(plan.status()));
      continue;
    }
    if (!args.Has("--quiet")) {
      std::cout << path << ": ok (plan " << plan->name << ", " << plan->steps.size() << " steps, "
                << plan->CaseCount() << " cases)\n";
    }
  }
  return code;
}

int Fmt(const Args& args) {
  const std::string& path = args.positional[0];
  absl::StatusOr<Plan> plan = plans::ParsePlanFile(path);
  if (!plan.ok()) {
    Report(plan.status());
    return ExitCodeFor(plan.status());
  }
  const std::string text = plans::PrintPlan(*plan);
  absl::Status s = WriteFileAtomically(args.Has("--in-place") ? path : "-", text);
  if (!s.ok()) {
    Report(s);
    return kExitFailure;
  }
  return kExitOk;
}

int Merge(const Args& args) {
  std::vector<Plan> inputs;
  inputs.reserve(args.positional.size());
  for (const std::string& path : args.positional) {
    absl::StatusOr<Plan> plan = plans::ParsePlanFile(path);
    if (!plan.ok()) {
      Report(plan.status());
      return ExitCodeFor(plan.status());
    }
    inputs.push_back(*std::move(plan));
  }
  std::vector<const Plan*> ptrs;
  for (const Plan& p : inputs) ptrs.push_back(&p);
  absl::StatusOr<Plan> merged = plans::MergePlans(ptrs, args.positional);
  if (!merged.ok()) {
    Report(merged.status());
    return kExitFailure;
  }
  absl::Status s = WriteFileAtomically(args.Get("--output"), plans::PrintPlan(*merged));
  if (!s.ok()) {
    Report(s);
    return kExitFailure;
  }
  size_t in_cases = 0;
  for (const Plan& p : inputs) in_cases += p.CaseCount();
  std::cerr << "merged " << inputs.size() << " plans: " << in_cases << " cases -> "
            << merged->CaseCount() << " unique\n";
  return kExitOk;
}

int Stats(const Args& args) {
  const std::string& path = args.positional[0];
  absl::StatusOr<Plan> plan = plans::ParsePlanFile(path);
  if (!plan.ok()) {
    Report(plan.status());
    return ExitCodeFor(plan.status());
  }
  const plans::PlanStats stats = plans::ComputeStats(*plan);
  if (!args.Has("--json")) {
    std::cout << plans::FormatStatsTable(stats);
    return kExitOk;
  }
  mural::v1::PlanStats proto = plans::ToProto(stats);
  proto.set_hash(plans::PlanHash(*plan));
  std::string json;
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(proto, &json, options).ok()) {
    std::cerr << "stats: cannot render JSON\n";
    return kExitFailure;
  }
  std::cout << json;
  return kExitOk;
}

int Hash(const Args& args) {
  int code = kExitOk;
  for (const std::string& path : args.positional) {
    absl::StatusOr<Plan> plan = plans::ParsePlanFile(path);
    if (!plan.ok()) {
      Report(plan.status());
      code = std::max(code, ExitCodeFor(plan.status()));
      continue;
    }
    std::cout << plans::PlanHash(*plan) << "  " << path << "\n";
  }
  return code;
}

}  // namespace

Command PlanCommand() {
  Command plan{.name = "plan", .summary = "Check, format, merge and summarize MuRAL-PL plans."};
  plan.subcommands.push_back(Command{
      .name = "check",
      .summary = "Validate plan files; exit 0 when all are valid, 1 with errors on stderr.",
      .usage = "FILE...",
      .flags = {{.name = "--quiet", .alias = "-q", .help = "print nothing for valid files"}},
      .min_positional = 1,
      .run = Check});
  plan.subcommands.push_back(Command{
      .name = "fmt",
      .summary = "Print a plan in canonical form (to stdout, or back into the file).",
      .usage = "FILE",
      .flags = {{.name = "--in-place", .alias = "-i", .help = "rewrite FILE instead of printing"}},
      .min_positional = 1,
      .max_positional = 1,
      .run = Fmt});
  plan.subcommands.push_back(
      Command{.name = "merge",
              .summary = "Merge the casebases of plans, dropping duplicate cases (counts add).",
              .usage = "-o OUT IN...",
              .flags = {{.name = "--output",
                         .alias = "-o",
                         .takes_value = true,
                         .help = "where to write the merged plan ('-' for stdout); required"}},
              .min_positional = 1,
              .run = [](const Args& args) {
                if (!args.Has("--output")) {
                  std::cerr << "mural plan merge: missing -o OUT (see 'mural plan merge --help')\n";
                  return kExitUsage;
                }
                return Merge(args);
              }});
  plan.subcommands.push_back(
      Command{.name = "stats",
              .summary = "Cases per step and role with success/failure totals (Tables 5.2-5.5).",
              .usage = "FILE",
              .flags = {{.name = "--json", .help = "print JSON instead of a table"}},
              .min_positional = 1,
              .max_positional = 1,
              .run = Stats});
  plan.subcommands.push_back(
      Command{.name = "hash",
              .summary = "Print the content hash (sha256 of the canonical form) of each plan.",
              .usage = "FILE...",
              .min_positional = 1,
              .run = Hash});
  return plan;
}

}  // namespace mural::cli
