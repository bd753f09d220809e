#include "cli/plan_commands.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "plans/merge.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "plans/proto_convert.h"
#include "plans/stats.h"

namespace mural::cli {
namespace {

using plans::Plan;

struct PlanFlags {
  std::vector<std::string> files;  // check, merge, hash
  std::string file;                // fmt, stats
  bool quiet = false;
  bool in_place = false;
  bool json = false;
  std::string output;
  double generalize = 0;  // merge: the §6.1 grid in metres, 0 = off
};

void Report(const absl::Status& s) { std::cerr << s.message() << "\n"; }

int Check(const PlanFlags& f) {
  int code = kExitOk;
  for (const std::string& path : f.files) {
    absl::StatusOr<Plan> plan = plans::ParsePlanFile(path);
    if (!plan.ok()) {
      Report(plan.status());
      code = std::max(code, ExitCodeFor(plan.status()));
      continue;
    }
    if (!f.quiet) {
      std::cout << path << ": ok (plan " << plan->name << ", " << plan->steps.size() << " steps, "
                << plan->CaseCount() << " cases)\n";
    }
  }
  return code;
}

int Fmt(const PlanFlags& f) {
  const std::string& path = f.file;
  absl::StatusOr<Plan> plan = plans::ParsePlanFile(path);
  if (!plan.ok()) {
    Report(plan.status());
    return ExitCodeFor(plan.status());
  }
  const std::string text = plans::PrintPlan(*plan);
  absl::Status s = WriteFileAtomically(f.in_place ? path : "-", text);
  if (!s.ok()) {
    Report(s);
    return kExitFailure;
  }
  return kExitOk;
}

int Merge(const PlanFlags& f) {
  std::vector<Plan> inputs;
  inputs.reserve(f.files.size());
  for (const std::string& path : f.files) {
    absl::StatusOr<Plan> plan = plans::ParsePlanFile(path);
    if (!plan.ok()) {
      Report(plan.status());
      return ExitCodeFor(plan.status());
    }
    inputs.push_back(*std::move(plan));
  }
  std::vector<const Plan*> ptrs;
  for (const Plan& p : inputs) ptrs.push_back(&p);
  absl::StatusOr<Plan> merged = plans::MergePlans(ptrs, f.files, {.generalize_grid = f.generalize});
  if (!merged.ok()) {
    Report(merged.status());
    return kExitFailure;
  }
  absl::Status s = WriteFileAtomically(f.output, plans::PrintPlan(*merged));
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

int Stats(const PlanFlags& f) {
  const std::string& path = f.file;
  absl::StatusOr<Plan> plan = plans::ParsePlanFile(path);
  if (!plan.ok()) {
    Report(plan.status());
    return ExitCodeFor(plan.status());
  }
  const plans::PlanStats stats = plans::ComputeStats(*plan);
  if (!f.json) {
    std::cout << plans::FormatStatsTable(stats);
    return kExitOk;
  }
  mural::v1::PlanStats proto = plans::ToProto(stats);
  proto.set_hash(plans::PlanHash(*plan));
  const absl::StatusOr<std::string> json = MessageJson(proto, /*multiline=*/true);
  if (!json.ok()) {
    std::cerr << "stats: cannot render JSON\n";
    return kExitFailure;
  }
  std::cout << *json;
  return kExitOk;
}

int Hash(const PlanFlags& f) {
  int code = kExitOk;
  for (const std::string& path : f.files) {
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

// A subcommand of `mural plan` that runs `body` on the flags it reads into a PlanFlags of
// its own (kept by the action).
std::pair<CLI::App*, PlanFlags*> Add(CLI::App& plan, const char* name, const char* summary,
                                     int (*body)(const PlanFlags&)) {
  auto f = std::make_shared<PlanFlags>();
  CLI::App* c = plan.add_subcommand(name, summary);
  flags::OnRun(*c, [f, body] { return body(*f); });
  return {c, f.get()};
}

}  // namespace

void AddPlanCommand(CLI::App& root) {
  CLI::App& plan =
      *root.add_subcommand("plan", "Check, format, merge and summarize MuRAL-PL plans.");
  auto [check, c] =
      Add(plan, "check", "Validate plan files; exit 0 when all are valid, 1 with errors on stderr.",
          Check);
  check->add_flag("-q,--quiet", c->quiet, "print nothing for valid files");
  check->add_option("FILE", c->files, "the plan files")->required();

  auto [fmt, f] =
      Add(plan, "fmt", "Print a plan in canonical form (to stdout, or back into the file).", Fmt);
  fmt->add_flag("-i,--in-place", f->in_place, "rewrite FILE instead of printing");
  fmt->add_option("FILE", f->file, "the plan file")->required();

  auto [merge, m] = Add(
      plan, "merge", "Merge the casebases of plans, dropping duplicate cases (counts add).", Merge);
  merge->add_option("-o,--output", m->output, "where to write the merged plan ('-' for stdout)")
      ->required()
      ->type_name("OUT");
  merge
      ->add_option("--generalize", m->generalize,
                   "also count as duplicates the type-identical cases whose dribble waypoints "
                   "and goto-position points fall in the same GRID-metre cells (§6.1 item 3)")
      ->type_name("GRID")
      ->check(CLI::PositiveNumber);
  merge->add_option("IN", m->files, "the plans to merge")->required();

  auto [stats, s] =
      Add(plan, "stats", "Cases per step and role with success/failure totals (Tables 5.2-5.5).",
          Stats);
  stats->add_flag("--json", s->json, "print JSON instead of a table");
  stats->add_option("FILE", s->file, "the plan file")->required();

  auto [hash, h] = Add(plan, "hash",
                       "Print the content hash (sha256 of the canonical form) of each plan.", Hash);
  hash->add_option("FILE", h->files, "the plan files")->required();
  flags::Group(plan);
}

}  // namespace mural::cli
