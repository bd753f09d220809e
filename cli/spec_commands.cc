#include "cli/spec_commands.h"

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "base/json.h"
#include "plans/printer.h"
#include "worker/trial.h"

namespace mural::cli {
namespace {

struct SpecFlags {
  std::string spec;
  bool json = false;
};

// The plan file as the spec names it, resolved and tidied (no "dir/../").
std::string PlanPath(const std::string& spec_path, const experiment::Experiment& e) {
  return std::filesystem::path(experiment::ResolvePlanFile(spec_path, e.spec.plan_file()))
      .lexically_normal()
      .string();
}

std::string ConditionText(const plans::Condition& c) {
  std::string text = "(" + c.name;
  plans::AppendArgs(c.args, &text);
  text += ")";
  return c.negated ? "(not " + text + ")" : text;
}

std::string Where(const std::string& plan_path, const plans::SourceLocation& loc) {
  return loc.known() ? absl::StrCat(plan_path, ":", loc.line, ":", loc.column) : plan_path;
}

std::string Verdict(const std::optional<bool>& h) {
  if (!h) return "no role";
  return *h ? "holds" : "fails";
}

// Why a role cannot start, in a few words; empty when it can.
std::string Problem(const worker::StartCheck::Role& r) {
  std::vector<std::string> why;
  if (!r.truth.perspective) {
    why.push_back("the first step has no perspective for this role");
  } else if (!r.truth.all()) {
    why.push_back("its first-step conditions do not all hold at kick-off");
  }
  if (!r.unseen.empty() && r.binds != r.role) {
    why.push_back(
        absl::StrCat("it never sees ", absl::StrJoin(r.unseen, ", "), " while looking around"));
  }
  if (r.binds.empty()) {
    why.push_back("no role binds");
  } else if (r.binds != r.role) {
    why.push_back(absl::StrCat("its player binds role ", r.binds, " instead"));
  }
  return absl::StrJoin(why, "; ");
}

std::string Text(const experiment::Experiment& e, const std::string& plan_path,
                 const worker::StartCheck& check) {
  const int step = e.plan.steps.front().number;
  std::string out =
      absl::StrFormat("spec %s (plan %s, %s): %s step %d at kick-off\n", e.spec.name(), e.plan.name,
                      plan_path, check.can_start() ? "the start satisfies" : "cannot start", step);
  for (int i = 0; i < e.spec.team_size() && i < static_cast<int>(check.roles.size()); ++i) {
    const mural::v1::RoleStart& start = e.spec.team(i);
    const worker::StartCheck::Role& r = check.roles[i];
    absl::StrAppendFormat(
        &out, "  role %s at (%s, %s) facing %s:", r.role, plans::FormatNumber(start.pose().x()),
        plans::FormatNumber(start.pose().y()), plans::FormatNumber(start.pose().body()));
    if (!r.truth.perspective) {
      out += " the first step has no perspective for it\n";
    } else {
      absl::StrAppendFormat(&out, " its step-%d perspective %s at rotation %s\n", step,
                            r.truth.all() ? "holds" : "does not hold",
                            plans::FormatNumber(r.truth.rotation));
      for (size_t c = 0; c < r.truth.holds.size(); ++c) {
        const plans::Condition& cond = r.truth.perspective->conditions[c];
        absl::StrAppendFormat(&out, "    %-7s %s  %s\n", Verdict(r.truth.holds[c]),
                              ConditionText(cond), Where(plan_path, cond.loc));
      }
    }
    absl::StrAppendFormat(
        &out, "    looking around it sees %s%s; it binds %s\n",
        r.sees.empty() ? "no teammate" : absl::StrJoin(r.sees, ", "),
        r.unseen.empty() ? "" : absl::StrCat(" (never ", absl::StrJoin(r.unseen, ", "), ")"),
        r.binds.empty() ? "no role" : "role " + r.binds);
    if (const std::string p = Problem(r); !p.empty()) out += "    problem: " + p + "\n";
  }
  return out;
}

std::string JsonOf(const experiment::Experiment& e, const std::string& plan_path,
                   const worker::StartCheck& check) {
  Json roles = Json::Array();
  for (const worker::StartCheck::Role& r : check.roles) {
    Json conditions = Json::Array();
    if (r.truth.perspective) {
      for (size_t c = 0; c < r.truth.holds.size(); ++c) {
        const plans::Condition& cond = r.truth.perspective->conditions[c];
        conditions.Push(Json::Object()
                            .Add("condition", Json::String(ConditionText(cond)))
                            .Add("at", Json::String(Where(plan_path, cond.loc)))
                            .Add("holds", Json::String(Verdict(r.truth.holds[c]))));
      }
    }
    Json sees = Json::Array(), unseen = Json::Array();
    for (const std::string& s : r.sees) sees.Push(Json::String(s));
    for (const std::string& s : r.unseen) unseen.Push(Json::String(s));
    roles.Push(Json::Object()
                   .Add("role", Json::String(r.role))
                   .Add("holds", Json::Bool(r.truth.all()))
                   .Add("rotation", Json::Number(r.truth.rotation))
                   .Add("conditions", std::move(conditions))
                   .Add("sees", std::move(sees))
                   .Add("never_sees", std::move(unseen))
                   .Add("binds", Json::String(r.binds))
                   .Add("problem", Json::String(Problem(r))));
  }
  return Json::Object()
             .Add("spec", Json::String(e.spec.name()))
             .Add("plan", Json::String(e.plan.name))
             .Add("can_start", Json::Bool(check.can_start()))
             .Add("roles", std::move(roles))
             .Dump() +
         "\n";
}

int Check(const SpecFlags& f) {
  absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(f.spec);
  if (!e.ok()) {
    std::cerr << e.status().message() << "\n";
    return ExitCodeFor(e.status());
  }
  absl::StatusOr<worker::StartCheck> check = worker::CheckStart(e->spec, e->plan);
  if (!check.ok()) {
    std::cerr << "mural spec check: " << f.spec << ": " << check.status().message() << "\n";
    return kExitFailure;
  }
  const std::string plan_path = PlanPath(f.spec, *e);
  std::cout << (f.json ? JsonOf(*e, plan_path, *check) : Text(*e, plan_path, *check));
  return check->can_start() ? kExitOk : kExitFailure;
}

}  // namespace

int RefuseUnstartable(const experiment::Experiment& e, const std::string& spec_path,
                      const std::string& command) {
  absl::StatusOr<worker::StartCheck> check = worker::CheckStart(e.spec, e.plan);
  if (!check.ok()) {
    std::cerr << command << ": " << spec_path << ": " << check.status().message() << "\n";
    return kExitFailure;
  }
  if (check->can_start()) return kExitOk;
  std::cerr << command << ": " << spec_path
            << ": the start cannot satisfy the plan's first step (every trial would fail); "
               "--skip-start-check runs it anyway\n"
            << Text(e, PlanPath(spec_path, e), *check);
  return kExitFailure;
}

void AddSpecCommand(CLI::App& root) {
  CLI::App& spec = *root.add_subcommand("spec", "Check experiment specs.");
  auto f = std::make_shared<SpecFlags>();
  CLI::App& check = *spec.add_subcommand(
      "check",
      "Can the spec's start satisfy its plan's first step? Per role: its conditions at "
      "kick-off and the teammates it sees while looking around. Exits 1 when it cannot.");
  check.add_option("SPEC", f->spec, "the experiment spec")->required();
  check.add_flag("--json", f->json, "print the check as JSON");
  flags::OnRun(check, [f] { return Check(*f); });
}

}  // namespace mural::cli
